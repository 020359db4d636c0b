import sqlite3

import pytest

from server import FakeClock, ImmutableTrialError, Session, SessionError, TrialState
from server.database import SCHEMA_VERSION
from server_helpers import run_trial_to_end


@pytest.fixture
def done_session(tmp_path):
    clock = FakeClock()
    s = Session.create(tmp_path / "s", seed=8, clock=clock, practice="none")
    s.register_participant("P01")
    completed = run_trial_to_end(s, clock, "P01", segments=1)
    info = s.start("P01")
    clock.advance(5)
    s.tick()
    clock.advance(200)
    s.tick()
    timed_out = s.trials("P01")[1]
    yield s, completed, timed_out
    s.close()


def test_database_is_wal_and_versioned(done_session):
    s, *_ = done_session
    assert s.db.query_one("PRAGMA journal_mode")[0] == "wal"
    assert s.db.query_one("PRAGMA user_version")[0] == SCHEMA_VERSION


def test_a_completed_trial_never_changes(done_session):
    s, completed, timed_out = done_session
    assert completed.state == TrialState.COMPLETED and timed_out.state == TrialState.TIMED_OUT
    for t in (completed, timed_out):
        with pytest.raises(ImmutableTrialError):
            with s.db.transaction() as c:
                c.execute("UPDATE trials SET segments_completed = 99 WHERE id = ?", (t.id,))
        with pytest.raises(ImmutableTrialError):
            with s.db.transaction() as c:
                c.execute("INSERT INTO trial_events (trial_id, kind, source, unix_ns, detail) VALUES (?, 'x', 'y', 0, '{}')", (t.id,))
        with pytest.raises(ImmutableTrialError):
            with s.db.transaction() as c:
                c.execute("DELETE FROM trials WHERE id = ?", (t.id,))
    # Even a raw connection that bypasses the server cannot change it.
    raw = sqlite3.connect(s.db.path)
    with pytest.raises(sqlite3.IntegrityError, match="immutable"):
        raw.execute("UPDATE trials SET state = 'running' WHERE id = ?", (completed.id,))
    raw.close()
    assert s.trial(completed.id) == completed
    assert s.trial(timed_out.id) == timed_out


def test_a_failed_write_leaves_nothing_half_written(done_session):
    s, *_ = done_session
    before = s.db.query_one("SELECT COUNT(*) FROM notes")[0]
    with pytest.raises(RuntimeError):
        with s.db.transaction() as c:
            c.execute("INSERT INTO notes (text, unix_ns) VALUES ('half', 0)")
            raise RuntimeError("crash in the middle")
    assert s.db.query_one("SELECT COUNT(*) FROM notes")[0] == before


def test_reopen_resumes_where_it_was(tmp_path):
    clock = FakeClock()
    with Session.create(tmp_path / "s", seed=9, clock=clock, practice="none") as s:
        s.register_participant("P01")
        run_trial_to_end(s, clock, "P01")
        run_trial_to_end(s, clock, "P01")
        expected = s.next_slot("P01")
        rows = s.trials("P01")
    with Session.open(tmp_path / "s", clock=FakeClock()) as s:
        assert s.recovered == []
        assert s.next_slot("P01") == expected and expected.number == 3
        assert s.trials("P01") == rows


def test_a_second_process_cannot_open_the_same_session(tmp_path):
    with Session.create(tmp_path / "s", seed=1, clock=FakeClock()):
        with pytest.raises(SessionError, match="open in another process"):
            Session.open(tmp_path / "s")


def test_create_refuses_an_existing_session_and_open_a_missing_one(tmp_path):
    Session.create(tmp_path / "s", seed=1, clock=FakeClock()).close()
    with pytest.raises(SessionError, match="already exists"):
        Session.create(tmp_path / "s", seed=1)
    with pytest.raises(SessionError, match="holds no session"):
        Session.open(tmp_path / "nothing")


def test_a_newer_schema_is_refused(tmp_path):
    Session.create(tmp_path / "s", seed=1, clock=FakeClock()).close()
    raw = sqlite3.connect(tmp_path / "s" / "session.sqlite3")
    raw.execute(f"PRAGMA user_version={SCHEMA_VERSION + 1}")
    raw.close()
    with pytest.raises(SessionError, match="schema version"):
        Session.open(tmp_path / "s")


def test_the_study_is_stored_with_the_session(tmp_path):
    from server_helpers import study_file

    path = study_file(tmp_path, countdown_s=2)
    Session.create(tmp_path / "s", path, seed=1, clock=FakeClock()).close()
    path.unlink()  # the study file is gone or edited: the session keeps its own copy
    with Session.open(tmp_path / "s", clock=FakeClock()) as s:
        assert s.study.model.countdown_s == 2
