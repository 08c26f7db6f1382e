"""The diagnosis' run budget (``workflow.Budget``): what a stage may spend, what it leaves out
and says, and a cap that holds whatever the stages ask."""
import math

from yaw_drake.diagnose.workflow import Budget


def test_a_stage_that_fits_gets_what_it_asks():
    b = Budget(50, reserve=13)
    b.spent = 13                                   # baseline and 12 signatures
    assert b.left() == 24
    assert b.afford(["a", "b"], 5, "round 1: fits", share=0.6) == (["a", "b"], 5)
    assert b.trimmed == []


def test_fewer_runs_each_then_fewer_tasks_the_first_kept_and_said():
    b = Budget(50, reserve=13)
    b.spent = 13
    tasks, per = b.afford(list("abcd"), 5, "round 1: fits", share=0.6, least=3)
    assert (tasks, per) == (list("abcd"), 3)       # floor(0.6 x 24) = 14 runs: 4 x 3
    assert b.trimmed == ["round 1: fits: 3 of 5 runs each"]
    tasks, per = b.afford(list("abcdef"), 5, "round 1: fits", share=0.6, least=3)
    assert (tasks, per) == (list("abcd"), 3)       # 6 x 3 > 14: the first four kept
    assert b.trimmed[-1] == "round 1: fits: 4 of 6 at 3 runs"
    b.spent = 35                                   # 2 left: below the least a fit is worth
    tasks, per = b.afford(["a"], 5, "round 2: fits", share=0.6, least=3)
    assert tasks == [] and "round 2: fits: 0 of 1" in b.trimmed


def test_the_reserve_is_never_spent_by_a_search():
    b = Budget(50, reserve=13)
    spent_by_searches = 0
    b.spent = 13
    for share in (0.6, 0.5, 0.5, 0.6, 0.5, 1.0, 1.0):      # the stages, in the workflow's order
        tasks, per = b.afford(list(range(6)), 16, "stage", share)
        b.spent += len(tasks) * per
        spent_by_searches += len(tasks) * per
    assert b.spent + b.reserve <= 50 and spent_by_searches <= 24
    assert b.left() >= 0


def test_no_cap():
    b = Budget(None, reserve=13)
    assert b.left() == math.inf
    assert b.afford(["a", "b"], 16, "joint") == (["a", "b"], 16) and b.trimmed == []
