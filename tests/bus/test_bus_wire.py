"""Wire payloads: round trips and rejection of malformed, NaN, oversized and wrong-version data."""

from __future__ import annotations

import json
import struct

import numpy as np
import pytest

from bus import (
    MAX_JSON_BYTES,
    MAX_POINTS,
    Event,
    HandSample,
    HoldReason,
    JointCommand,
    JointState,
    SolverState,
    TrialControl,
    WireError,
)
from bus.wire import codec

Q = np.linspace(-1.0, 1.0, 7)


def _samples():
    return {
        "hand": HandSample(seq=3, t_ns=10**18, valid=True, position=[0.1, -0.2, 0.3], quaternion=[0, 0, np.sin(0.2), np.cos(0.2)]),
        "command": JointCommand(seq=2**64 - 1, t_ns=5, q=Q, gripper=1.0),
        "state": JointState(seq=7, t_ns=8, q=Q, dq=-Q, gripper=0.25, held=True, clipped=True, hold_reason=HoldReason.WATCHDOG, command_seq=6),
        "solver": SolverState(
            seq=1, t_ns=2, particles=np.arange(60.0).reshape(10, 6), curve=np.ones((50, 6)), ideal=np.zeros((3, 6)),
            projection=np.arange(6.0), hand=None, segment=2, controller_s=1e-4, ik_s=3e-5, total_s=2e-4,
        ),
    }


BINARY = list(_samples())


def _fields(obj):
    return {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in vars(obj).items()}


@pytest.mark.parametrize("name", BINARY)
def test_binary_round_trip_is_exact(name):
    obj = _samples()[name]
    back = type(obj).from_bytes(obj.to_bytes())
    assert _fields(back) == _fields(obj)


def test_sizes_are_compact():
    s = _samples()
    assert len(s["hand"].to_bytes()) == 77
    assert len(s["command"].to_bytes()) == 84
    assert len(s["state"].to_bytes()) == 150


def test_missing_hand_is_invalid_never_a_zero_pose():
    missing = HandSample.missing(seq=4, t_ns=9)
    back = HandSample.from_bytes(missing.to_bytes())
    assert back.valid is False and back.position is None and back.quaternion is None
    with pytest.raises(WireError, match="valid sample needs"):
        HandSample(seq=1, t_ns=1, valid=True)


@pytest.mark.parametrize("name", BINARY)
def test_wrong_magic_type_version_and_length_are_named(name):
    obj = _samples()[name]
    data = bytearray(obj.to_bytes())
    cls = type(obj)
    with pytest.raises(WireError, match="magic"):
        cls.from_bytes(b"XX" + bytes(data[2:]))
    other = bytearray(data)
    other[2] = 1 if data[2] != 1 else 2
    with pytest.raises(WireError, match="payload type"):
        cls.from_bytes(bytes(other))
    newer = bytearray(data)
    newer[3] = 99
    with pytest.raises(WireError, match="version 99"):
        cls.from_bytes(bytes(newer))
    with pytest.raises(WireError, match="bytes"):
        cls.from_bytes(bytes(data[:-1]))
    with pytest.raises(WireError, match="bytes"):
        cls.from_bytes(bytes(data) + b"\0")
    with pytest.raises(WireError, match="header"):
        cls.from_bytes(b"SD")
    with pytest.raises(WireError, match="must be bytes"):
        cls.from_bytes("text")


def _poke_double(data: bytes, index: int, value: float) -> bytes:
    """Replace the ``index``-th float64 after the 20-byte header (+ ``skip`` bytes) with ``value``."""
    out = bytearray(data)
    struct.pack_into("<d", out, index, value)
    return bytes(out)


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_values_are_rejected(bad):
    s = _samples()
    with pytest.raises(WireError, match="finite"):
        HandSample.from_bytes(_poke_double(s["hand"].to_bytes(), 20 + 1 + 8, bad))
    with pytest.raises(WireError, match="finite"):
        JointCommand.from_bytes(_poke_double(s["command"].to_bytes(), 20 + 8 * 3, bad))
    with pytest.raises(WireError, match="finite"):
        JointState.from_bytes(_poke_double(s["state"].to_bytes(), 20 + 8 * 9, bad))
    with pytest.raises(WireError, match="finite"):
        SolverState.from_bytes(_poke_double(s["solver"].to_bytes(), len(s["solver"].to_bytes()) - 8, bad))
    with pytest.raises(WireError, match="finite"):
        JointCommand(seq=1, t_ns=1, q=[0, 0, 0, bad, 0, 0, 0])


def test_value_ranges_and_shapes_are_checked():
    with pytest.raises(WireError, match="gripper"):
        JointCommand(seq=1, t_ns=1, q=Q, gripper=1.5)
    with pytest.raises(WireError, match=r"shape \(7,\)"):
        JointCommand(seq=1, t_ns=1, q=Q[:5])  # 6 or 7 joints (issue 15); 5 is no arm's
    with pytest.raises(WireError, match="seq"):
        JointCommand(seq=-1, t_ns=1, q=Q)
    with pytest.raises(WireError, match="unit quaternion"):
        HandSample(seq=1, t_ns=1, valid=True, position=[0, 0, 0], quaternion=[0, 0, 0, 0])
    with pytest.raises(WireError, match="contradicts"):
        JointState(seq=1, t_ns=1, q=Q, dq=Q, held=True, hold_reason=HoldReason.NONE)
    with pytest.raises(WireError, match="hold_reason 42 is unknown"):
        JointState(seq=1, t_ns=1, q=Q, dq=Q, held=True, hold_reason=42)
    hand = bytearray(_samples()["hand"].to_bytes())
    hand[20] = 7
    with pytest.raises(WireError, match="flags byte"):
        HandSample.from_bytes(bytes(hand))


def test_quaternion_is_renormalised_and_arrays_are_read_only():
    h = HandSample(seq=1, t_ns=1, valid=True, position=[0, 0, 0], quaternion=[0, 0, 0, 1.0005])
    assert np.linalg.norm(h.quaternion) == pytest.approx(1.0)
    with pytest.raises(ValueError):
        h.position[0] = 1.0


def test_solver_state_size_limits():
    with pytest.raises(WireError, match=f"at most {MAX_POINTS}"):
        SolverState(seq=1, t_ns=1, particles=np.zeros((MAX_POINTS + 1, 6)))
    big = SolverState(seq=1, t_ns=1, particles=np.zeros((MAX_POINTS, 6)), curve=np.zeros((MAX_POINTS, 6)), ideal=np.zeros((MAX_POINTS, 6)))
    assert SolverState.from_bytes(big.to_bytes()).curve.shape == (MAX_POINTS, 6)
    with pytest.raises(WireError, match="exceeds the maximum"):
        SolverState.from_bytes(big.to_bytes() + b"\0" * 48)
    data = bytearray(_samples()["solver"].to_bytes())
    struct.pack_into("<H", data, 20 + 4 + 1, 5000)  # particle count over the limit
    with pytest.raises(WireError, match="count 5000 exceeds"):
        SolverState.from_bytes(bytes(data))
    struct.pack_into("<H", data, 20 + 4 + 1, 11)  # count disagrees with the length
    with pytest.raises(WireError, match="need exactly"):
        SolverState.from_bytes(bytes(data))


def test_trial_control_round_trip_and_required_fields():
    msg = TrialControl(action="start", task="stirring", trial=2, condition="sdc", controller="sdc", parameters={"w1": 0.4})
    assert TrialControl.from_bytes(msg.to_bytes()) == msg
    assert TrialControl.from_bytes(TrialControl(action="gripper", gripper=1.0).to_bytes()).gripper == 1.0
    with pytest.raises(WireError, match="needs task, trial"):
        TrialControl.from_bytes(b'{"action": "start"}')
    with pytest.raises(WireError, match="needs controller"):
        TrialControl.from_bytes(b'{"action": "set_controller"}')


@pytest.mark.parametrize(
    "payload, needle",
    [
        (b'{"action": "fly"}', "'start', 'stop'"),
        (b'{"action": "gripper", "gripper": 2}', "gripper"),
        (b'{"action": "gripper", "gripper": NaN}', "finite"),
        (b'{"action": "stop", "parameters": {"w1": Infinity}}', "finite"),
        (b'{"action": "stop", "colour": "red"}', "colour"),
        (b'{"action": "stop", "v": 2}', "v"),
        (b'{"action": "start", "task": "a/b", "trial": 1}', "task"),
        (b"not json", "Invalid JSON"),
        (b"\xff\xfe", "Invalid"),
        (b"[1, 2]", "TrialControl"),
    ],
)
def test_trial_control_rejections_name_the_problem(payload, needle):
    with pytest.raises(WireError, match="TrialControl") as info:
        TrialControl.from_bytes(payload)
    assert needle in str(info.value)


def test_json_size_limit_on_decode_and_encode():
    huge = json.dumps({"kind": "x", "message": "", "detail": {"pad": "a" * MAX_JSON_BYTES}}).encode()
    with pytest.raises(WireError, match="exceeds the maximum"):
        Event.from_bytes(huge)
    with pytest.raises(WireError, match="at most"):
        Event(kind="x", detail={"pad": "a" * MAX_JSON_BYTES}).to_bytes()


def test_event_round_trip_and_kind_format():
    ev = Event(kind="hubo.hold", source="hubo/arm", level="warning", message="held", detail={"reason": "WATCHDOG", "age_s": 0.12})
    assert Event.from_bytes(ev.to_bytes()) == ev
    with pytest.raises(WireError, match="kind"):
        Event.from_bytes(b'{"kind": "Bad Kind"}')
    with pytest.raises(WireError, match="level"):
        Event.from_bytes(b'{"kind": "x", "level": "panic"}')


def test_header_layout_is_documented():
    assert codec.HEADER.size == 20
    data = _samples()["command"].to_bytes()
    assert data[:2] == b"SD" and data[2] == codec.PayloadType.JOINT_COMMAND and data[3] == 1


def test_joint_command_encode_is_the_wire_form_and_refuses_what_the_constructor_refuses():
    q = np.linspace(-1.0, 1.0, 7)
    assert JointCommand.encode(5, 7, q, 0.5) == JointCommand(seq=5, t_ns=7, q=q, gripper=0.5).to_bytes()
    assert JointCommand.from_bytes(JointCommand.encode(5, 7, q, 0.5)).seq == 5
    for seq, q_bad, gripper, match in [(1, np.full(7, np.nan), 0.0, "finite"), (1, q, 1.5, "gripper"),
                                       (-1, q, 0.0, "seq"), (1, np.zeros(5), 0.0, "shape"), (1, q, float("nan"), "gripper")]:
        with pytest.raises(WireError, match=match):
            JointCommand.encode(seq, 1, q_bad, gripper)


def test_joint_command_encode_names_a_gripper_that_is_not_a_number():
    with pytest.raises(WireError, match="gripper must be a number"):
        JointCommand.encode(1, 1, np.zeros(7), None)


def test_hand_sample_fast_decode_equals_the_checked_one():
    """bytes take the one-pass decode, a bytearray the checked path: same fields, same rejections."""
    rng = np.random.default_rng(4)
    for i in range(50):
        quat = rng.normal(size=4)
        quat *= (1.0 + rng.uniform(-9e-4, 9e-4)) / np.linalg.norm(quat)  # off unit, inside the tolerance
        version, flags = ((1, 1), (2, 1), (2, 3))[i % 3]  # v1 valid; v2 valid new; v2 valid repeated
        data = codec.pack_header(codec.PayloadType.HAND_SAMPLE, version, int(rng.integers(1 << 62)), int(rng.integers(1 << 62)))
        data += struct.pack("<B3d4d", flags, *rng.normal(size=3), *quat)
        fast, checked = HandSample.from_bytes(data), HandSample.from_bytes(bytearray(data))
        assert _fields(fast) == _fields(checked)
        assert not fast.position.flags.writeable and not fast.quaternion.flags.writeable
    far = codec.pack_header(codec.PayloadType.HAND_SAMPLE, 1, 1, 1) + struct.pack("<B3d4d", 1, 0, 0, 0, 0, 0, 0, 1.01)
    with pytest.raises(WireError, match="unit quaternion"):
        HandSample.from_bytes(far)


def test_joint_command_fast_decode_equals_the_checked_one():
    rng = np.random.default_rng(6)
    for _ in range(30):
        cmd = JointCommand(seq=int(rng.integers(1 << 62)), t_ns=int(rng.integers(1 << 62)), q=rng.normal(size=7), gripper=float(rng.uniform()))
        data = cmd.to_bytes()
        fast, checked = JointCommand.from_bytes(data), JointCommand.from_bytes(bytearray(data))
        assert _fields(fast) == _fields(checked) == _fields(cmd)
        assert not fast.q.flags.writeable
    for gripper in (1.5, float("nan")):
        bad = codec.pack_header(codec.PayloadType.JOINT_COMMAND, 1, 1, 1) + struct.pack("<7dd", *Q, gripper)
        with pytest.raises(WireError, match="gripper"):
            JointCommand.from_bytes(bad)


def test_a_hand_sample_renumbered_on_the_wire_is_the_sample_with_that_seq():
    hand = _samples()["hand"]
    back = HandSample.from_bytes(hand.to_bytes(seq=77))
    assert back.seq == 77 and _fields(back) == {**_fields(hand), "seq": 77}
    assert HandSample.from_bytes(HandSample.missing(1, 2).to_bytes(seq=5)).seq == 5
    with pytest.raises(WireError, match="seq"):
        hand.to_bytes(seq=-1)


def test_a_republished_hand_sample_is_marked_not_new_and_version_1_payloads_still_decode():
    hand = _samples()["hand"]
    assert hand.new and HandSample.from_bytes(hand.to_bytes()).new
    again = HandSample.from_bytes(hand.to_bytes(seq=8, new=False))
    assert not again.new and again.valid and again.seq == 8 and np.allclose(again.position, hand.position)
    assert not HandSample.from_bytes(HandSample.missing(1, 2, new=False).to_bytes()).new
    assert HandSample.from_bytes(HandSample.missing(1, 2).to_bytes()).new
    # a version-1 payload (what the first round's bridges sent): valid byte 0/1, always a new sample
    v1 = codec.pack_header(codec.PayloadType.HAND_SAMPLE, 1, 3, 10**18) + struct.pack("<B3d4d", 1, 0.1, -0.2, 0.3, 0, 0, 0, 1)
    old = HandSample.from_bytes(v1)
    assert old.valid and old.new and old.seq == 3 and np.allclose(old.position, [0.1, -0.2, 0.3])
    with pytest.raises(WireError, match="flags byte"):  # version 1 had no repeated bit
        HandSample.from_bytes(v1[:20] + bytes([3]) + v1[21:])
    v3 = codec.pack_header(codec.PayloadType.HAND_SAMPLE, 3, 3, 1) + v1[20:]
    with pytest.raises(WireError, match="version 3; this build reads version 1 or 2"):
        HandSample.from_bytes(v3)
    with pytest.raises(WireError, match="new must be a bool"):
        HandSample(seq=1, t_ns=1, valid=False, new=1)


def test_six_joint_arm_round_trip():
    """A 6-joint arm (the UR5) on the same wire: the payload's length says how many joints (issue 15)."""
    q6 = np.array([0.1, -1.2, 1.8, -0.6, 1.3, 0.2])
    command = JointCommand(seq=3, t_ns=4, q=q6, gripper=0.5)
    data = command.to_bytes()
    assert len(data) == 76 and JointCommand.encode(3, 4, q6, 0.5) == data
    back = JointCommand.from_bytes(data)
    np.testing.assert_array_equal(back.q, q6)
    state = JointState(seq=5, t_ns=6, q=q6, dq=-q6, gripper=0.25, clipped=True, command_seq=3)
    data = state.to_bytes()
    assert len(data) == 134
    back = JointState.from_bytes(data)
    np.testing.assert_array_equal(back.q, q6)
    np.testing.assert_array_equal(back.dq, -q6)
    assert back.clipped and back.command_seq == 3 and back.gripper == 0.25
    with pytest.raises(WireError, match=r"76 \(6 joints\) or 84 \(7 joints\)"):
        JointCommand.from_bytes(command.to_bytes()[:-1])
    with pytest.raises(WireError, match=r"dq must have shape \(6,\)"):
        JointState(seq=5, t_ns=6, q=q6, dq=Q)
