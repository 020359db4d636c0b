from collections import Counter

import pytest

from server import FakeClock, Session, assign, participant_seed
from server.assignment import block_order

CONDITIONS = ["sdc", "svf", "direct", "overhelp"]
TASKS = ["toy_on_peg", "pouring", "stirring"]


def test_32_participants_give_8_per_condition(tmp_path):
    with Session.create(tmp_path / "s", seed=2018, clock=FakeClock()) as session:
        for i in range(32):
            session.register_participant(f"P{i + 1:02d}")
        assert session.group_sizes() == {"sdc": 8, "svf": 8, "direct": 8, "overhelp": 8}


@pytest.mark.parametrize("seed", [0, 1, 7, 123456789])
def test_group_sizes_never_differ_by_more_than_one(seed):
    counts = Counter()
    for k in range(37):  # every prefix, odd ones included
        counts[assign(CONDITIONS, TASKS, seed, k).condition] += 1
        sizes = [counts[c] for c in CONDITIONS]
        assert max(sizes) - min(sizes) <= 1, (k, counts)
    assert sorted(counts.values()) == [9, 9, 9, 10]


def test_blocks_are_randomized_and_reproducible():
    orders = {tuple(block_order(CONDITIONS, 5, b)) for b in range(20)}
    assert len(orders) > 5  # not the same permutation every block
    assert assign(CONDITIONS, TASKS, 5, 13) == assign(CONDITIONS, TASKS, 5, 13)
    assert [assign(CONDITIONS, TASKS, 5, k).condition for k in range(8)] != \
           [assign(CONDITIONS, TASKS, 6, k).condition for k in range(8)]


def test_task_order_is_randomized_per_participant_and_a_permutation():
    orders = [assign(CONDITIONS, TASKS, 99, k).task_order for k in range(60)]
    assert all(sorted(o) == sorted(TASKS) for o in orders)
    assert len(set(orders)) == 6  # all 3! orders occur


def test_every_seed_is_recorded_and_reopening_keeps_them(tmp_path):
    with Session.create(tmp_path / "s", seed=31337, clock=FakeClock()) as session:
        p = session.register_participant("P01")
        q = session.register_participant("P02")
        assert p.seed == participant_seed(31337, 0) and q.seed == participant_seed(31337, 1)
        assert p.seed != q.seed
    with Session.open(tmp_path / "s", clock=FakeClock()) as session:
        assert session.seed == 31337
        assert session.db.meta()["session_seed"] == "31337"
        again = session.participant("P01")
        assert (again.seed, again.condition, again.task_order) == (p.seed, p.condition, p.task_order)
        expected = assign(session.study.condition_names, session.study.task_names, 31337, 1)
        assert session.participant("P02").condition == expected.condition


def test_a_random_session_seed_is_drawn_and_stored(tmp_path):
    with Session.create(tmp_path / "a", clock=FakeClock()) as a, Session.create(tmp_path / "b", clock=FakeClock()) as b:
        assert a.seed != b.seed
        assert int(a.db.meta()["session_seed"]) == a.seed
