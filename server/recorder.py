"""The per-trial recorder: every stream of the rig and every server event into one MCAP file.

    recorder = TrialRecorder(path, transport=transport, keys=RigKeys("default"), clock=clock)
    recorder.start()                 # subscribes to sdc/<rig>/** and starts the writer thread
    recorder.record_event(event)     # the server's own events (countdown, start, stop, ...)
    recorder.close(summary={...})    # the summary message, then the MCAP summary section

Bus callbacks only stamp the receive time (``clock.now_ns()``) and queue the payload; one writer
thread decodes, writes and flushes the file at least every ``flush_interval_s`` (a complete MCAP
chunk each time, fsync'ed by default), so a kill -9 loses at most that much and leaves a file that
:func:`server.log_reader.read_trial_log` reads. A payload that fails to decode is counted per key,
logged (rate-limited) and written to ``/recorder/rejected``; it never stops the recorder.
"""

from __future__ import annotations

import json
import logging
import os
import queue
import threading
import time
from collections import Counter
from pathlib import Path
from typing import Callable

from mcap.writer import CompressionType, Writer

from bus import Event, RigKeys, Transport
from server.channels import (
    BUS_CHANNELS, REJECTED, SERVER_EVENTS, TRIAL_SUMMARY, ChannelSpec, raw_channel, raw_message, rejected_message,
)
from server.clock import Clock, MonotonicClock
from server.errors import RecorderError
from server.foxglove_log import FoxgloveScene

log = logging.getLogger("server.recorder")

PROFILE = "sdc"
"""MCAP profile string of the lab's trial logs."""
DEFAULT_FLUSH_INTERVAL_S = 0.5
"""Flush period (s): a kill -9 loses at most this much (the issue asks for <= 1 s)."""
_STOP = object()


class TrialRecorder:
    """One MCAP file for one trial attempt (see the module docstring).

    ``transport``/``keys``: subscribe to ``keys.all`` (None records only what is passed in).
    ``clock``: the session's monotonic clock; ``wall_ns``: the epoch source used once for the anchor.
    ``anchor_ns``: ``(unix_ns, monotonic_ns)`` pairing the clock with the epoch (the session's, so both
    agree); None takes one when the file is opened.
    ``own_sources``: event sources on the bus to skip because they are recorded directly
    (the server's own events arrive both ways).
    ``foxglove``: the scene written on Foxglove's standard schemas beside the raw channels
    (:mod:`server.foxglove_log`); True: the arm alone; False: none.
    """

    def __init__(
        self,
        path: str | Path,
        *,
        transport: Transport | None = None,
        keys: RigKeys | None = None,
        clock: Clock | None = None,
        metadata: dict[str, str] | None = None,
        own_sources: tuple[str, ...] = (),
        flush_interval_s: float = DEFAULT_FLUSH_INTERVAL_S,
        fsync: bool = True,
        compression: str = "zstd",
        wall_ns: Callable[[], int] = time.time_ns,
        anchor_ns: tuple[int, int] | None = None,
        foxglove: FoxgloveScene | bool = True,
    ) -> None:
        if transport is not None and keys is None:
            raise RecorderError("a recorder on a transport needs the rig's keys (RigKeys(rig))")
        if not 0 < flush_interval_s <= 1.0:
            raise RecorderError(f"flush_interval_s must be in (0, 1] s; got {flush_interval_s!r}")
        if compression not in ("zstd", "lz4", "none"):
            raise RecorderError(f"compression {compression!r} is unknown; known: zstd, lz4, none")
        self.path = Path(path)
        self.transport = transport
        self.keys = keys
        self.clock: Clock = clock or MonotonicClock()
        self.own_sources = frozenset(own_sources)
        self.flush_interval_s = float(flush_interval_s)
        self.fsync = fsync
        self._compression = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}[compression]
        self._metadata = dict(metadata or {})
        self._wall_ns = wall_ns
        self._anchor = anchor_ns
        self._foxglove: FoxgloveScene | None = FoxgloveScene() if foxglove is True else (foxglove or None)
        self._queue: queue.SimpleQueue = queue.SimpleQueue()
        self._thread: threading.Thread | None = None
        self._subscription = None
        self._file = None
        self._writer: Writer | None = None
        self._channels: dict[str, int] = {}
        self._schemas: dict[str, int] = {}
        self._lock = threading.Lock()
        self._state = "new"
        self._last_reject_log: dict[str, float] = {}
        self.anchor_unix_ns = 0
        self.anchor_monotonic_ns = 0
        self.counts: Counter[str] = Counter()
        """Messages written per topic."""
        self.malformed: Counter[str] = Counter()
        """Payloads that failed to decode, per bus key."""
        self.write_errors = 0
        """Messages that could not be written (logged)."""
        self.last_flush_monotonic: float | None = None
        """``time.monotonic()`` of the last flush to disk (None before the first)."""

    # -- lifecycle ---------------------------------------------------------------------------------

    def start(self) -> "TrialRecorder":
        """Create the file (parents too), write header and clock metadata, subscribe, start writing."""
        with self._lock:
            if self._state != "new":
                raise RecorderError(f"recorder for {self.path} was already started")
            if self.path.exists():
                raise RecorderError(f"{self.path} exists; a trial log is never overwritten")
            self.path.parent.mkdir(parents=True, exist_ok=True)
            try:
                self._file = open(self.path, "xb")
            except OSError as exc:
                raise RecorderError(f"cannot create {self.path}: {exc}") from None
            self._writer = Writer(self._file, chunk_size=256 * 1024, compression=self._compression)
            self._writer.start(profile=PROFILE, library="sdc-lab server.recorder")
            if self._anchor is None:
                self.anchor_monotonic_ns = self.clock.now_ns()
                self.anchor_unix_ns = int(self._wall_ns())
            else:
                self.anchor_unix_ns, self.anchor_monotonic_ns = (int(x) for x in self._anchor)
            self._writer.add_metadata("sdc.clock", {
                "log_time": "receive time: anchor_unix_ns + (monotonic_ns - anchor_monotonic_ns), one clock per session",
                "publish_time": "the payload's source timestamp t_ns (ns since the Unix epoch) when it has one",
                "anchor_unix_ns": str(self.anchor_unix_ns),
                "anchor_monotonic_ns": str(self.anchor_monotonic_ns),
            })
            if self._metadata:
                self._writer.add_metadata("sdc.trial", {str(k): str(v) for k, v in self._metadata.items()})
            if self._foxglove is not None:
                self._start_foxglove_locked()
            self._flush_locked()
            self._state = "running"
            self._thread = threading.Thread(target=self._run, name=f"recorder {self.path.name}", daemon=True)
            self._thread.start()
        if self.transport is not None:
            self._subscription = self.transport.subscribe(self.keys.all, self._on_payload)
        return self

    def _start_foxglove_locked(self) -> None:
        t = self._log_time(self.clock.now_ns())
        for name, media_type, data in self._foxglove.attachments():
            self._writer.add_attachment(create_time=t, log_time=t, name=name, media_type=media_type, data=data)
        for spec, message in self._foxglove.initial(t):
            self._write_locked(spec, t, message, t)

    def close(self, summary: dict | None = None) -> None:
        """Stop receiving, write everything queued, ``summary`` on ``/trial/summary``, finish the file."""
        with self._lock:
            if self._state != "running":
                return
            self._state = "closing"
        if self._subscription is not None:
            try:
                self._subscription.close()
            except Exception:  # noqa: BLE001 - a closed transport must not keep the file open
                log.exception("recorder: closing the subscription failed")
        if summary is not None:
            self._queue.put(("summary", self._log_time(self.clock.now_ns()), summary))
        self._queue.put(_STOP)
        if self._thread is not None:
            self._thread.join()
        with self._lock:
            try:
                self._writer.finish()
                self._file.flush()
                if self.fsync:
                    os.fsync(self._file.fileno())
            finally:
                self._file.close()
                self._state = "closed"

    def __enter__(self) -> "TrialRecorder":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def running(self) -> bool:
        return self._state == "running"

    # -- input ---------------------------------------------------------------------------------------

    def _log_time(self, monotonic_ns: int) -> int:
        return self.anchor_unix_ns + (int(monotonic_ns) - self.anchor_monotonic_ns)

    def _on_payload(self, key: str, payload: bytes) -> None:
        # On a transport thread: stamp and queue only.
        self._queue.put(("bus", self._log_time(self.clock.now_ns()), key, payload))

    def record_event(self, event: Event, *, at_monotonic_ns: int | None = None) -> None:
        """Record one of the server's own events on ``/server/events`` (at ``at_monotonic_ns``, default now)."""
        if self._state != "running":
            raise RecorderError(f"recorder for {self.path} is not running ({self._state})")
        t = self.clock.now_ns() if at_monotonic_ns is None else at_monotonic_ns
        self._queue.put(("server", self._log_time(t), event))

    def message_count(self) -> int:
        """Messages written so far (all topics; safe from any thread)."""
        with self._lock:
            return sum(self.counts.values())

    def log_time_of(self, monotonic_ns: int) -> int:
        """The MCAP ``log_time`` of a time on the session clock (ns)."""
        return self._log_time(monotonic_ns)

    # -- writer thread -------------------------------------------------------------------------------

    def _run(self) -> None:
        next_flush = time.monotonic() + self.flush_interval_s
        dirty = False
        while True:
            timeout = max(next_flush - time.monotonic(), 0.0)
            try:
                item = self._queue.get(timeout=timeout)
            except queue.Empty:
                item = None
            if item is _STOP:
                break
            if item is not None:
                try:
                    self._write_item(item)
                    dirty = True
                except Exception:  # noqa: BLE001 - one bad message must not stop the log
                    self.write_errors += 1
                    log.exception("recorder: could not write a message to %s", self.path)
            if time.monotonic() >= next_flush:
                if dirty:
                    with self._lock:
                        self._flush_locked()
                    dirty = False
                next_flush = time.monotonic() + self.flush_interval_s

    def _write_item(self, item) -> None:
        kind = item[0]
        if kind == "bus":
            _, log_time, key, payload = item
            self._write_bus(log_time, key, payload)
        elif kind == "server":
            _, log_time, event = item
            self._write(SERVER_EVENTS, log_time, event.model_dump(mode="json"), event.t_ns)
        elif kind == "summary":
            _, log_time, summary = item
            self._write(TRIAL_SUMMARY, log_time, summary, log_time)

    def _write_bus(self, log_time: int, key: str, payload: bytes) -> None:
        try:
            suffix = self.keys.relative(key)
        except ValueError:
            suffix = key
        spec = BUS_CHANNELS.get(suffix)
        if spec is None:
            if suffix.startswith(("alive/", "heartbeat/")):  # liveliness signals, not data
                return
            self._write(raw_channel(suffix), log_time, raw_message(key, payload), log_time)
            return
        try:
            message, source_ns = spec.decode(payload)
        except Exception as exc:  # noqa: BLE001 - malformed input is data, not a crash
            self._reject(log_time, key, payload, f"{type(exc).__name__}: {exc}")
            return
        if suffix == "events" and message.get("source") in self.own_sources:
            return
        self._write(spec, log_time, message, source_ns)
        if self._foxglove is not None:
            for scene_spec, scene_message in self._foxglove.on_message(suffix, message, log_time):
                self._write(scene_spec, log_time, scene_message, log_time)

    def _reject(self, log_time: int, key: str, payload: bytes, reason: str) -> None:
        self.malformed[key] += 1
        now = time.monotonic()
        if now - self._last_reject_log.get(key, -1e9) >= 1.0:
            self._last_reject_log[key] = now
            log.warning("recorder: malformed payload on %s (%d so far): %s", key, self.malformed[key], reason)
        self._write(REJECTED, log_time, rejected_message(key, reason, payload), log_time)

    def _write(self, spec: ChannelSpec, log_time: int, message: dict, publish_time: int) -> None:
        with self._lock:
            self._write_locked(spec, log_time, message, publish_time)

    def _write_locked(self, spec: ChannelSpec, log_time: int, message: dict, publish_time: int) -> None:
        data = json.dumps(message, separators=(",", ":"), allow_nan=False).encode()
        channel = self._channels.get(spec.topic)
        if channel is None:
            schema = self._schemas.get(spec.schema_name)
            if schema is None:
                schema = self._writer.register_schema(spec.schema_name, "jsonschema", spec.schema_bytes())
                self._schemas[spec.schema_name] = schema
            channel = self._writer.register_channel(spec.topic, "json", schema)
            self._channels[spec.topic] = channel
        self.counts[spec.topic] += 1
        self._writer.add_message(channel, log_time=max(int(log_time), 0), data=data,
                                 publish_time=max(int(publish_time), 0), sequence=self.counts[spec.topic] & 0xFFFFFFFF)

    def _flush_locked(self) -> None:
        self._writer.flush()
        if self.fsync:
            os.fsync(self._file.fileno())
        self.last_flush_monotonic = time.monotonic()
