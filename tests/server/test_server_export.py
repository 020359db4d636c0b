import datetime
import sqlite3
import zipfile

import pytest

from bus import MemoryTransport, RigKeys
from sdc.cli import main as sdc_main
from server import (
    ExportError, FakeClock, Session, export_filename, export_session, export_session_bytes, read_trial_log, safe_component,
)
from server_helpers import one_of_each, run_trial_to_end

P = "pilot_1_" + datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d")
"""The zip's name and top folder: the session's directory (sanitized) and the date it was created."""
SAFE_MEMBER = r"^[A-Za-z0-9_-][A-Za-z0-9._-]*(/[A-Za-z0-9_-][A-Za-z0-9._-]*)*$"


@pytest.fixture
def session_dir(tmp_path):
    clock = FakeClock()
    transport = MemoryTransport()
    directory = tmp_path / "pilot 1"
    with Session.create(directory, seed=4, clock=clock, transport=transport, practice="none") as s:
        s.register_participant("P01")
        info = s.start("P01")
        clock.advance(5)
        s.tick()
        for key, payload in one_of_each(RigKeys("default")).items():
            transport.publish(key, payload)
        s.fail()
        run_trial_to_end(s, clock, "P01")
    return directory


def test_export_zip_holds_database_logs_and_csvs(session_dir, tmp_path):
    target = tmp_path / "out.zip"
    result = export_session(session_dir, target)
    assert result.path == target.resolve()
    with zipfile.ZipFile(target) as zf:
        names = zf.namelist()
        assert set(names) == set(result.members)
        assert all(n.startswith(f"{P}/") for n in names)
        import re
        assert all(re.match(SAFE_MEMBER, n) for n in names), names
        assert f"{P}/session.sqlite3" in names
        assert {f"{P}/summaries/trials.csv", f"{P}/summaries/participants.csv",
                f"{P}/summaries/questionnaire.csv"} <= set(names)
        logs = sorted(n for n in names if n.endswith(".mcap"))
        assert len(logs) == 2 and logs[0].startswith(f"{P}/trials/P01/")
        zf.extractall(tmp_path / "unzipped")
    db = sqlite3.connect(tmp_path / "unzipped" / P / "session.sqlite3")
    assert db.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    assert db.execute("SELECT state FROM trials ORDER BY id").fetchall() == [("failed",), ("completed",)]
    db.close()
    log = read_trial_log(tmp_path / "unzipped" / logs[0])
    assert "/solver/state" in log.topics()
    trials_csv = (tmp_path / "unzipped" / P / "summaries" / "trials.csv").read_text().splitlines()
    assert len(trials_csv) == 3


def test_export_refuses_overwrite_unless_forced(session_dir, tmp_path):
    target = tmp_path / "out.zip"
    target.write_bytes(b"precious")
    with pytest.raises(ExportError, match="--force"):
        export_session(session_dir, target)
    assert target.read_bytes() == b"precious"
    export_session(session_dir, target, force=True)
    assert zipfile.is_zipfile(target)


def test_export_targets_are_checked(session_dir, tmp_path):
    with pytest.raises(ExportError, match="must end in .zip"):
        export_session(session_dir, tmp_path / "out.tar")
    with pytest.raises(ExportError, match="inside the session directory"):
        export_session(session_dir, session_dir / "trials" / "x.zip")
    with pytest.raises(ExportError, match="does not exist"):
        export_session(session_dir, tmp_path / "missing" / "x.zip")
    (tmp_path / "empty").mkdir()
    with pytest.raises(ExportError, match="holds no session"):
        export_session(tmp_path / "empty", tmp_path / "x.zip")
    assert not list(tmp_path.glob("*.zip")) and not list(tmp_path.glob(".*.tmp"))


def test_stray_files_and_symlinks_are_not_exported(session_dir, tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("outside the data directory")
    (session_dir / "trials" / "P01" / "evil.mcap").symlink_to(secret)
    (session_dir / "trials" / "link").symlink_to(tmp_path)
    (session_dir / "trials" / "P01" / "notes.txt").write_text("not a log")
    weird = session_dir / "trials" / "P01" / "we ird$name.mcap"
    weird.write_bytes(b"x")
    result = export_session(session_dir, tmp_path / "out.zip")
    with zipfile.ZipFile(tmp_path / "out.zip") as zf:
        names = zf.namelist()
        for n in names:
            assert b"outside the data directory" not in zf.read(n)
    assert f"{P}/trials/P01/we_ird_name.mcap" in names
    assert not any("evil" in n or "link" in n or "notes" in n for n in names)
    assert len(result.skipped) == 3


def test_safe_component():
    assert safe_component("../../etc/passwd") == "etc_passwd"
    assert safe_component(".hidden") == "hidden"
    assert safe_component("") == "unnamed"
    assert safe_component("a b/c") == "a_b_c"


def test_download_bytes_and_cli(session_dir, tmp_path, capsys):
    data = export_session_bytes(session_dir)
    assert data[:2] == b"PK" and export_filename(session_dir) == f"{P}.zip"
    target = tmp_path / "cli.zip"
    assert sdc_main(["export", str(session_dir), "--to", str(target)]) == 0
    assert "wrote" in capsys.readouterr().out and zipfile.is_zipfile(target)
    assert sdc_main(["export", str(session_dir), "--to", str(target)]) == 2
    assert "--force" in capsys.readouterr().err
    assert sdc_main(["export", str(session_dir), "--to", str(target), "--force"]) == 0
