"""Issue 11's fault suite: the rig's three processes and the session server in separate network namespaces.

Needs root and CAP_NET_ADMIN (ip netns, veth pairs, a bridge; without them every test skips and says
why; CI runs as root, so CI runs it). Faults go through a userspace relay per host (tests/netns/relay.py:
``tc netem`` is not in this kernel): delay +- jitter, TCP-honest loss (a lost segment is retransmitted
after an RTO, the stream waits behind it) and a pulled cable. Every assertion is made on the Hubo
bridge's own robot/state, recorded in its namespace, and on the events. Numbers are printed per
scenario (``pytest -s tests/netns``) as ``NUMBERS <scenario> {...}``.
"""

from __future__ import annotations

import json
import signal
import sys
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from faultrig import FaultRig, max_step_ratio, outage_numbers, records  # noqa: E402
from netlab import NetLab, why_not  # noqa: E402

REASON = why_not()
pytestmark = [pytest.mark.netns, pytest.mark.integration, pytest.mark.slow,
              pytest.mark.skipif(REASON is not None, reason=REASON or "")]

HOLD_WITHIN_S = 0.13
FOLLOW_AGAIN_WITHIN_S = 1.0
OLDEST_FOLLOWED_S = 0.5
ALARM_WITHIN_S = 0.2


def report(name: str, numbers: dict) -> None:
    print(f"NUMBERS {name} {json.dumps(numbers, default=lambda x: round(x, 4) if isinstance(x, float) else str(x))}", flush=True)


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("netns")
    net = NetLab(workdir).up()
    yield net
    net.down()


@pytest.fixture(scope="module")
def mutual(lab):
    rig = FaultRig(lab, lab.workdir, "mutual").start()
    yield rig
    rig.stop()


def _completed(result: dict) -> bool:
    return result.get("end") == "trial.completed"


@pytest.mark.timeout(200)
@pytest.mark.parametrize("topology", ["router", "client", "mutual"])  # one rig at a time
def test_a_trial_across_the_hosts_in_each_documented_topology(lab, topology, request):
    rig = request.getfixturevalue("mutual") if topology == "mutual" else FaultRig(lab, lab.workdir, topology)
    try:
        if topology != "mutual":
            rig.start()
        result = rig.trial()
        events = [r for r in rig.recorded("server") if r["k"] == "event" and result.get("t_start", 0) <= r["t"] <= result.get("t_end", 0) + 0.5]
        states = [r for r in rig.recorded("hubo") if r["k"] == "state" and result.get("t_start", 0) <= r["t"] <= result.get("t_end", 0)]
        numbers = {"end": result.get("end"), "duration_s": result.get("t_end", 0) - result.get("t_start", 0),
                   "segments": sum(e["kind"] == "segment.complete" for e in events), "states": len(states),
                   "max_step_over_limit": max_step_ratio(states)}
        report(f"topology-{topology}", numbers)
        assert _completed(result), result
        assert numbers["segments"] == 3
        assert states and numbers["max_step_over_limit"] <= 1.05
    finally:
        if topology != "mutual":
            rig.stop()


@pytest.mark.timeout(120)
def test_5_ms_delay_and_1_percent_loss_on_the_robot_link(mutual):
    mutual.lab.relay("hubo", delay_ms=5, jitter_ms=1, loss=0.01, rto_ms=200)
    try:
        result = mutual.trial()
    finally:
        mutual.lab.relay("hubo", delay_ms=0, jitter_ms=0, loss=0.0)
    t0, t1 = result.get("t_start", 0), result.get("t_end", 0)
    sent = {r["seq"] for r in mutual.recorded("server") if r["k"] == "cmd" and t0 + 0.5 <= r["t"] <= t1 - 0.5}
    crossed = {r["seq"] for r in mutual.recorded("hubo") if r["k"] == "cmd" and t0 <= r["t"] <= t1 + 1.0}
    states = [r for r in mutual.recorded("hubo") if r["k"] == "state" and t0 <= r["t"] <= t1]
    followed = {s["cseq"] for s in states}
    numbers = {"end": result.get("end"), "sent": len(sent), "arrival_ratio": len(sent & crossed) / max(len(sent), 1),
               "followed_ratio_lower_bound": len(sent & followed) / max(len(sent), 1),
               "held_share": sum(s["held"] for s in states) / max(len(states), 1), "max_step_over_limit": max_step_ratio(states)}
    report("delay-5ms-loss-1pct-robot", numbers)
    assert _completed(result), result
    assert numbers["arrival_ratio"] >= 0.99
    assert numbers["max_step_over_limit"] <= 1.05


def _outage(rig: FaultRig, host: str, seconds: float, name: str) -> dict:
    after = rig.begin_trial()
    assert rig.wait_event("trial.started", time.monotonic() - 5, 30) is not None
    time.sleep(1.5)
    t_down = rig.lab.relay(host, down=True)
    time.sleep(seconds)
    t_up = rig.lab.relay(host, down=False)
    result = rig.trial_result(after)
    time.sleep(1.0)
    rig.wait_alive(rig.TOKENS[host])  # the observers linked to it again: what it publishes next is recorded
    numbers = outage_numbers(rig.recorded("hubo"), rig.recorded("server"), t_down, t_up)
    numbers["end"] = result.get("end")
    if numbers["following_again_after_s"] is None:
        # the trial ended during the outage: how soon a lab gets the arm moving again with the next trial
        nxt = rig.trial()
        again = outage_numbers(rig.recorded("hubo"), rig.recorded("server"), t_down, t_up)
        numbers.update(next_trial=nxt.get("end"), following_again_with_the_next_trial_s=again["following_again_after_s"],
                       oldest_command_followed_with_the_next_trial_s=again["oldest_command_followed_s"])
    report(name, numbers)
    return numbers


def _assert_outage(numbers: dict) -> None:
    assert numbers["held_at_all"], numbers
    assert numbers["hold_after_last_command_s"] is not None and numbers["hold_after_last_command_s"] <= HOLD_WITHIN_S, numbers
    assert numbers["following_again_after_s"] is not None and numbers["following_again_after_s"] <= FOLLOW_AGAIN_WITHIN_S, numbers
    assert numbers["oldest_command_followed_s"] is not None and numbers["oldest_command_followed_s"] <= OLDEST_FOLLOWED_S, numbers
    assert numbers["max_step_over_limit"] <= 1.05, numbers


@pytest.mark.timeout(150)
def test_the_robot_link_down_2_s_mid_trial(mutual):
    _assert_outage(_outage(mutual, "hubo", 2.0, "robot-link-down-2s"))


@pytest.mark.timeout(150)
def test_the_solver_link_down_5_s_mid_trial(mutual):
    _assert_outage(_outage(mutual, "solver", 5.0, "solver-link-down-5s"))


def _first_alarm(rig: FaultRig, since: float, about: str) -> float | None:
    times = [r["t"] for where in ("server", "hubo") for r in rig.recorded(where)
             if r["k"] == "event" and r["t"] >= since and r["level"] in ("warning", "error")
             and (r["kind"] in ("trial.interrupted", "solver.hold", "hubo.hold") or r["detail"].get("role") == about)]
    return min(times) - since if times else None


FAULTS = [(how, h) for how in ("kill-9", "sigstop-2s") for h in ("solver", "hubo", "mocap", "server")]


@pytest.mark.timeout(200)
@pytest.mark.parametrize("how, host", FAULTS)
def test_a_process_killed_or_stopped_mid_trial_holds_the_arm_alarms_and_rejoins(mutual, host, how):
    others = {h: p.popen.pid for h, p in mutual.procs.items() if h != host}
    after = mutual.begin_trial()
    assert mutual.wait_event("trial.started", time.monotonic() - 5, 40) is not None
    time.sleep(1.0)
    proc = mutual.procs[host]
    if how == "kill-9":
        t_fault = proc.signal(signal.SIGKILL)
        proc.popen.wait(10)
        time.sleep(2.0)
    else:
        t_fault = proc.signal(signal.SIGSTOP)
        time.sleep(2.0)
        proc.signal(signal.SIGCONT)
    time.sleep(0.5)
    alarm = _first_alarm(mutual, t_fault, host)
    states = [r for r in mutual.recorded("hubo") if r["k"] == "state" and r["t"] >= t_fault - 1.0]
    held = next((s for s in states if s["t"] >= t_fault and s["held"]), None)
    if how == "kill-9":
        mutual.respawn(host)
    else:
        time.sleep(1.5)  # a lease for the observers to notice the gone-and-back token
        mutual.wait_alive(mutual.TOKENS[host])
    result_interrupted = None if (how, host) == ("kill-9", "server") else mutual.trial_result(after, 60)
    rejoin = mutual.reset()  # the whole rig moves the arm again, the process back (restarted after kill -9)
    solver_hold = [r["t"] - t_fault for r in mutual.recorded("server") if r["k"] == "event" and r["kind"] == "solver.hold" and r["t"] >= t_fault]
    numbers = {"alarm_after_s": alarm, "held_after_s": None if held is None else held["t"] - t_fault,
               "solver_hold_after_s": min(solver_hold) if solver_hold else None,
               "interrupted_trial": result_interrupted and result_interrupted.get("end"), "rejoined": rejoin.get("end"),
               "max_step_over_limit": max_step_ratio([s for s in states if s["t"] <= t_fault + 3.0])}
    report(f"{how}-{host}", numbers)
    assert all(mutual.procs[h].popen.pid == pid and mutual.procs[h].popen.poll() is None for h, pid in others.items()), \
        "another process had to restart"
    assert alarm is not None and alarm <= ALARM_WITHIN_S, numbers
    if host != "hubo":
        assert held is not None, numbers
    assert numbers["max_step_over_limit"] <= 1.05, numbers
    assert rejoin.get("end") == "robot.reset_done", rejoin
    assert any(not r["held"] for r in mutual.recorded("hubo") if r["k"] == "state" and r["t"] >= rejoin["t_start"]), \
        "the arm did not follow the rig again"


def _session_trial(srv, fault=None) -> tuple[dict, float | None]:
    """One trial through the session server: ``fault()`` (returns its time) 1 s into control; the result and fault time."""
    n = len(srv.lines)
    srv.send("trial")
    assert srv.wait_line(lambda l: l.startswith(("started", "{")), 90, after=n) is not None, srv.lines[-10:]
    t_fault = None
    if fault is not None:
        time.sleep(1.0)
        t_fault = fault()
    line = srv.wait_line(lambda l: l.startswith("{"), 150, after=n)
    assert line is not None, srv.lines[-10:]
    return json.loads(line), t_fault


@pytest.mark.timeout(400)
def test_the_consoles_session_server_records_a_lost_rig_process_and_runs_on_once_it_is_back(mutual, tmp_path):
    """The real server code (Session, RigSupervision, RigLink, as ``sdc console`` wires them) in place of the
    headless driver: a trial interrupted by a kill -9 of the solver and by a SIGSTOP of the Hubo bridge is
    recorded ``interrupted`` (with the lost process) and its slot offered again; with the processes back a
    trial completes."""
    mutual.procs["server"].stop()  # the session server takes the server host's address
    argv = [sys.executable, str(Path(__file__).parent / "session_server.py"), "--data", str(tmp_path / "session"),
            *mutual.bus_args("server")]
    since = time.monotonic()
    srv = mutual.lab.spawn("server", "session-server", argv, marker="ready").wait_ready(120)
    mutual.wait_seen("server/console", since)
    try:
        numbers = {}
        for how, victim in (("kill-9", "solver"), ("sigstop-2s", "hubo")):
            proc = mutual.procs[victim]

            def fault():
                t = proc.signal(signal.SIGKILL if how == "kill-9" else signal.SIGSTOP)
                if how == "sigstop-2s":
                    time.sleep(2.0)
                    proc.signal(signal.SIGCONT)
                return t

            result, t_fault = _session_trial(srv, fault)
            seen = [r for r in mutual.recorded("server") if r["k"] == "event" and r["t"] >= t_fault]
            recorded = next((r["t"] - t_fault for r in seen if r["kind"] == "trial.interrupted" and r["source"] == "server/console"), None)
            alarm = next((r["t"] - t_fault for r in seen if r["level"] in ("warning", "error") and
                          (r["detail"].get("role") == victim or r["kind"] in ("trial.interrupted", "hubo.hold", "solver.hold"))), None)
            numbers[f"{how}-{victim}"] = {"state": result["state"], "recorded_interrupted_after_s": recorded,
                                          "first_alarm_after_s": alarm, "offered_again": result["next_number"] == result["number"],
                                          "end_reason": result["end_reason"]}
            assert result["state"] == "interrupted" and f"{victim}/" in result["end_reason"], result
            assert result["next_number"] == result["number"], "an interrupted trial's slot must be offered again"
            assert alarm is not None and alarm <= ALARM_WITHIN_S, numbers
            if how == "kill-9":
                assert recorded is not None and recorded <= ALARM_WITHIN_S, numbers
                mutual.respawn(victim)
            else:
                assert recorded is not None and recorded <= 1.5, numbers  # at the liveliness lease
            time.sleep(2.0)  # the rig whole again (a returning process's tokens within a lease)
        result, _ = _session_trial(srv)
        numbers["after"] = {"state": result["state"], "segments": result["segments"], "attempt": result["attempt"]}
        report("session-server", numbers)
        from studies import load_study

        total = len(load_study("paper_hri2018").task(result["task"]).segments)
        assert result["state"] == "completed" and result["segments"] == total and result["attempt"] >= 2, result
    finally:
        srv.stop()
        mutual.respawn("server")


@pytest.mark.timeout(200)
def test_a_peer_without_credentials_cannot_move_the_arm_of_an_access_controlled_rig(lab, mutual):
    from bus.credentials import write_credentials

    mutual.stop()  # its own rig on the same addresses

    creds = lab.workdir / "creds"
    if not creds.exists():
        write_credentials(creds, rig_name="netns", auth="tls")
    rig = FaultRig(lab, lab.workdir, "mutual", security={"auth": "tls", "credentials_dir": str(creds)})
    rig.obs_files = {k: v.with_name(v.stem + "-tls.jsonl") for k, v in rig.obs_files.items()}
    try:
        rig.start()
        after = rig.begin_trial()
        assert rig.wait_event("trial.started", time.monotonic() - 5, 40) is not None
        here = Path(__file__).parent
        targets = [a for peer in ("hubo", "solver") for a in ("--connect", lab.via("router", peer))]
        anonymous = lab.spawn("router", "intruder-anonymous", [sys.executable, str(here / "intruder.py"), *targets, "--seconds", "3"])
        tool = lab.spawn("router", "intruder-tool", [sys.executable, str(here / "intruder.py"), *targets, "--seconds", "3",
                                                   "--rig-config", str(rig.rig_file), "--role", "tool"])
        for p in (anonymous, tool):
            assert p.wait_line(lambda l: l.startswith("done"), 40) is not None, p.lines
        result = rig.trial_result(after)
        states = [r for r in rig.recorded("hubo") if r["k"] == "state"]
        events = [r for r in rig.recorded("hubo") if r["k"] == "event"]
        numbers = {"end": result.get("end"), "max_command_seq_followed": max(s["cseq"] for s in states),
                   "estops": sum(e["kind"] == "hubo.estop" for e in events)}
        report("access-control-intruders", numbers)
        assert numbers["max_command_seq_followed"] < 770_000 and numbers["estops"] == 0, numbers
        assert _completed(result), result
    finally:
        rig.stop()
