"""Hand samples from the bus, written as the project's CSV as they come (what ``sdc record`` does).

Only new samples are written: a sample the mocap bridge republished because its source had nothing
newer (``HandSample.new`` False) is counted, not written, so the file keeps the tracker's own timing
and replays as it was recorded. ``t_s`` is the sample's source time (``t_ns``) from the first sample;
a sample older than the previous one (clock step, reordering) is dropped and counted. Invalid samples
are rows with empty pose fields.
"""

from __future__ import annotations

from typing import TextIO

from bus.wire import HandSample
from robot_bridge.mocap.recordings.project_csv import HEADER, format_row, header_lines


class HandCsvWriter:
    """Writes :class:`bus.wire.HandSample` rows to ``out`` (a text file); ``notes`` go into the header."""

    def __init__(self, out: TextIO, notes: list[str]) -> None:
        self.out = out
        self.first_t_ns: int | None = None
        self.last_t_ns: int | None = None
        self.written = 0
        self.occluded = 0
        self.repeated = 0
        """Republished samples (not new) left out."""
        self.out_of_order = 0
        """Samples older than the previous one, left out."""
        out.write("\n".join([*header_lines(notes), ",".join(HEADER)]) + "\n")

    def write(self, sample: HandSample) -> bool:
        """Write ``sample`` if it is new and not older than the last one; True when written."""
        if not sample.new:
            self.repeated += 1
            return False
        if self.last_t_ns is not None and sample.t_ns < self.last_t_ns:
            self.out_of_order += 1
            return False
        if self.first_t_ns is None:
            self.first_t_ns = sample.t_ns
        self.last_t_ns = sample.t_ns
        pose = [*sample.position, *sample.quaternion] if sample.valid else None
        self.out.write(format_row((sample.t_ns - self.first_t_ns) * 1e-9, pose) + "\n")
        self.written += 1
        self.occluded += not sample.valid
        return True

    def finish(self) -> None:
        """A closing comment with the counts (readers skip ``#`` lines anywhere)."""
        self.out.write(f"# recorded {self.written} samples ({self.occluded} occluded); left out {self.repeated} republished "
                       f"and {self.out_of_order} out-of-order samples\n")
