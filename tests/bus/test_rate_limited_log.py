"""Quiet logs (issue 11): a burst of rejections writes a bounded number of lines and counts every one."""

from __future__ import annotations

import logging

from bus.memory import MemoryTransport
from bus.keys import RigKeys
from bus.rate_limited_log import RateLimitedLog
from bus.reporter import EventReporter
from bus.wire import Event
from helpers import Clock


class Lines(logging.Handler):
    def __init__(self) -> None:
        super().__init__()
        self.records: list[logging.LogRecord] = []

    def emit(self, record) -> None:
        self.records.append(record)


def _capture(name: str) -> tuple[logging.Logger, Lines]:
    logger = logging.getLogger(name)
    lines = Lines()
    logger.addHandler(lines)
    logger.setLevel(logging.DEBUG)
    logger.propagate = False
    return logger, lines


def test_first_occurrence_then_one_summary_per_period_with_the_count():
    logger, lines = _capture("test.quiet.basic")
    clock = Clock()
    quiet = RateLimitedLog(logger, period_s=10.0, clock=clock)
    for k in range(1000):  # 1000 in 20 s: the first, then a summary at 10 s and at 20 s
        clock.t = k * 0.02
        quiet.warning("bad", "bad payload %d", k)
    clock.t = 20.0
    quiet.warning("bad", "bad payload %d", 1000)
    assert quiet.counts["bad"] == 1001
    messages = [r.getMessage() for r in lines.records]
    assert messages[0] == "bad payload 0"
    assert messages[1] == "500 more x bad since the last line (501 in all); the latest: bad payload 500"
    assert messages[2] == "500 more x bad since the last line (1001 in all); the latest: bad payload 1000"
    assert len(messages) == 3
    quiet.warning("bad", "bad payload %d", 1001)
    assert quiet.close() == 1 and lines.records[-1].getMessage().startswith("1 more x bad")
    assert quiet.close() == 0


def test_a_60_s_fuzz_of_three_keys_through_the_reporter_writes_few_lines_and_counts_all():
    logger, lines = _capture("bus.events")
    clock = Clock()
    keys = RigKeys("fuzz")
    bus = MemoryTransport()
    published: list[Event] = []
    bus.subscribe(keys.events, lambda key, payload: published.append(Event.from_bytes(payload)))
    reporter = EventReporter(bus, keys, "hubo/arm", clock=clock)
    targets = [keys.robot_command, keys.trial_control, keys.mocap_hand]
    n = 11_000  # what one 60 s fuzz once wrote as warning lines
    for k in range(n):
        clock.t = 60.0 * k / n
        reporter.rejected(targets[k % 3], f"payload {k} is malformed" if k < 3000 else f"bad magic b'{k}'")
    assert sum(reporter.rejections.values()) == n
    assert reporter.rejections[keys.robot_command] == (n + 2) // 3
    # per key: a first line for each of at most 16 distinct reasons ("bad magic" is one, whatever its value),
    # then the others share one topic: its first line and one summary per 10 s over 60 s
    assert len(lines.records) <= 3 * (16 + 1 + 6), len(lines.records)
    assert sum("bad magic" in r.getMessage() for r in lines.records) <= 3 * (1 + 6)
    # the events carry the counts: their sum plus what is still pending is every rejection
    rejected_events = [e for e in published if e.kind == "payload.rejected"]
    assert len(rejected_events) <= 3 * (60 / 0.5 + 1)
    pending = sum(reporter._pending.values())
    assert sum(e.detail["count"] for e in rejected_events) + pending == n
    logger.handlers.clear()
    logger.propagate = True
