"""Building small session directories with known trial outcomes (no rig: the experimenter marks everything)."""

from __future__ import annotations

from server import FakeClock, Session


class Builder:
    """A session on a fake clock; :meth:`trial` plays one slot with a chosen outcome."""

    def __init__(self, directory, seed: int = 1) -> None:
        self.clock = FakeClock()
        self.session = Session.create(directory, "paper_hri2018", seed=seed, practice="none", clock=self.clock)
        self.study = self.session.study

    def register(self, pid: str) -> str:
        return self.session.register_participant(pid).condition

    def _control(self, pid: str) -> None:
        self.session.start(pid)
        self.clock.advance(self.session.study.model.countdown_s)
        self.session.tick()

    def trial(self, pid: str, outcome: str, *, times=(), at: float = 0.0, hits: int = 0) -> None:
        """Play the participant's next slot.

        ``complete``: one segment at each of ``times`` (s since control), the last completes it;
        ``timeout``: ``len(times)`` segments then the time limit; ``fail``: segments at ``times``,
        the experimenter ends it as failed at ``at``; ``abort``: abort at ``at``. ``hits`` edge hits at the start.
        """
        self._control(pid)
        t = 0.0
        for _ in range(hits):
            self.session.mark_edge_hit()
        for ti in times:
            self.clock.advance(ti - t)
            t = ti
            self.session.mark_segment()
        if outcome == "timeout":
            self.clock.advance(self.study.model.trial_time_limit_s - t + 0.01)
            self.session.tick()
        elif outcome == "fail":
            self.clock.advance(at - t)
            self.session.fail()
        elif outcome == "abort":
            self.clock.advance(at - t)
            self.session.abort()
        else:
            assert outcome == "complete"
        assert self.session.active_trial is None

    def segments(self, task: str) -> int:
        return len(self.study.task(task).segments)

    def close(self) -> None:
        self.session.close()
