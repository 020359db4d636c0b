"""The section 5.4 measure at its edges: clipping, the refused inputs, the defaults. Written to kill the
mutants of ``performance`` that the worked examples let survive (scripts/mutation_check.py, run on
server/summary.py before issue 13 moved the measure, unchanged, into server/scoring.py)."""

from __future__ import annotations

import pytest

from server import performance, score_trial
from server.scoring import check_rule


def test_time_is_clipped_to_0_and_t_max_and_segments_to_0_and_s_max():
    assert performance("segments", 0.5, 120.0, segments=1, segments_total=1) == pytest.approx(119.5 / 120)
    assert performance("segments", -5.0, 120.0, segments=1, segments_total=1) == 1.0  # before the start: t = 0
    assert performance("segments", 500.0, 120.0, segments=1, segments_total=1) == 0.0
    assert performance("segments", 60.0, 120.0, segments=0, segments_total=3) == 0.0
    assert performance("segments", 60.0, 120.0, segments=-2, segments_total=3) == 0.0
    assert performance("segments", 60.0, 120.0, segments=7, segments_total=3) == 0.5
    assert performance("edge_hits", 60.0, 120.0, edge_hits=-3, e_max=20) == 0.5


def test_the_smallest_allowed_limits_work_and_smaller_ones_are_refused_by_name():
    assert performance("edge_hits", 60.0, 120.0, edge_hits=0, e_max=1) == 0.5
    assert performance("segments", 60.0, 120.0, segments=1, segments_total=1) == 0.5
    for t_max in (0.0, -5.0):
        with pytest.raises(ValueError, match="t_max must be > 0 s"):
            performance("segments", 1.0, t_max, segments=1, segments_total=1)
    with pytest.raises(ValueError, match="s_max must be >= 1"):
        performance("segments", 1.0, 120.0, segments=0, segments_total=0)
    with pytest.raises(ValueError, match="e_max must be >= 1"):
        performance("edge_hits", 1.0, 120.0, edge_hits=0, e_max=0)
    with pytest.raises(ValueError, match="proficiency 'speed' is unknown; known: segments, edge_hits"):
        performance("speed", 1.0, 120.0)


def test_the_defaults_are_no_segments_of_one_and_no_hits_of_twenty():
    assert performance("segments", 60.0, 120.0) == 0.0
    assert performance("segments", 60.0, 120.0, segments=1) == 0.5
    assert performance("edge_hits", 60.0, 120.0) == 0.5
    assert performance("edge_hits", 60.0, 120.0, edge_hits=10) == 0.25


def test_the_scored_t_is_clipped_to_t_max_and_falls_back_to_elapsed_then_t_max():
    def t(**kw):
        args = {"state": "completed", "kind": "trial", "proficiency": "segments", "elapsed_s": 50.0, "finish_s": None,
                "segments": 3, "segments_total": 3, "edge_hits": 0, "e_max": 20, "t_max_s": 120.0, **kw}
        return score_trial(**args).t_s
    assert t(elapsed_s=130.0, finish_s=125.0) == 120.0
    assert t(finish_s=40.0) == 40.0  # the last segment's time
    assert t() == 50.0  # no finish time: the elapsed time
    assert t(elapsed_s=None) == 120.0
    assert t(finish_s=-1.0) == 0.0


def test_a_one_segment_trial_scores_out_of_one_and_no_segments_is_never_finished():
    one = score_trial(state="completed", kind="trial", proficiency="segments", elapsed_s=61.0, finish_s=60.0,
                      segments=1, segments_total=1, edge_hits=0, e_max=20, t_max_s=120.0)
    assert one.scored and one.finished and one.p == 0.5
    none = score_trial(state="completed", kind="practice", proficiency="segments", elapsed_s=30.0, finish_s=None,
                       segments=0, segments_total=0, edge_hits=0, e_max=20, t_max_s=120.0)
    assert not none.scored and not none.finished and none.p is None
    assert check_rule("end_time") == "end_time"
    with pytest.raises(ValueError, match="unfinished-trial rule 'never' is unknown; known: t_max, end_time"):
        check_rule("never")


def test_a_time_limit_under_a_second_is_a_time_limit():
    assert performance("segments", 0.25, 0.5, segments=1, segments_total=1) == 0.5
