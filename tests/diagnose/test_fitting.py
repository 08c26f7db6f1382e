"""The joint search of two named effects (``fitting.fit_joint``): effects fitted one at a time
share what each explains of the other; searched together from sizes off the truth, both come
back to it."""
import math

from yaw_drake.diagnose import effects as E
from yaw_drake.diagnose.evaluate import run_job
from yaw_drake.diagnose.fitting import JointTask, fit_joint, score
from yaw_drake.diagnose.synth import synth
from yaw_drake.diagnose.workflow import Diagnosis, Options

from .diagnose_helpers import hide_at, threshold_size

# a clearance and a friction whose sizes the static sweep correlates (fitted one at a time on
# a suite record they came out 37 % and 7 % off; the coordinate steps did not move them)
HIDDEN = {"rod_end_backlash@input": 2.5, "joint_friction@forward_cable": 1.5}


def test_joint_fit_recovers_two_correlated_sizes(tmp_path):
    true = {k: m * threshold_size("static_sweep", None, k) for k, m in HIDDEN.items()}
    path, _ = synth("static_sweep", tmp_path / "rec.csv",
                    hides=[hide_at("static_sweep", k, m)[0] for k, m in HIDDEN.items()],
                    seed=3, perturb=0.0)
    d = Diagnosis([path], Options(workers=0, progress=False))
    start = tuple((*E.split_key(k), f * true[k]) for k, f in zip(HIDDEN, (0.65, 1.4)))
    J0, _, _ = score(d.cases, [run_job(c.job(start)) for c in d.cases])
    j = fit_joint(JointTask(d.cases, start, budget=16))
    assert j["J"] < J0
    assert j["runs"] <= 16
    for k, s in zip(HIDDEN, j["sizes"]):
        assert abs(s / true[k] - 1.0) < 0.12, (k, s, true[k])
    assert all(math.isfinite(e) for e in j["excess"])


def test_signatures_run_where_the_maneuver_can_see_them(tmp_path):
    """A PCU support 5x softer (its reference size) leaves no trace on a pedal release, whose
    detection threshold is ~150x: its screening signature is run at twice the threshold; a
    friction, visible at its reference size, stays there."""
    path, _ = synth("pedal_release", tmp_path / "rec.csv", seed=1)
    d = Diagnosis([path], Options(workers=0, progress=False))
    pcu, fr = ("pcu_support_compliance", ""), ("joint_friction", "pedal")
    thr = threshold_size("pedal_release", None, "pcu_support_compliance")
    assert thr > E.EFFECTS["pcu_support_compliance"].reference_size
    assert d._signature_size(pcu) == min(2.0 * thr, E.EFFECTS[pcu[0]].size_bounds[1])
    assert 2.0 * threshold_size("pedal_release", None, "joint_friction@pedal") \
        < E.EFFECTS["joint_friction"].reference_size
    assert d._signature_size(fr) == E.EFFECTS["joint_friction"].reference_size


def test_a_fit_whose_evaluations_do_not_bracket_its_optimum_is_unresolved():
    """The polish runs when the profile through a fit's evaluations is flat or opens downward
    (its interval would be the search's bounds), not only when the residual stays high."""
    from yaw_drake.diagnose.workflow import unresolved
    best = 8e-4
    sizes = [best * math.exp(d) for d in (-0.3, -0.15, 0.0, 0.15, 0.3)]
    curved = [(s, 50.0 * math.log(s / best) ** 2, None) for s in sizes]
    shoulder = [(s, -10.0 * math.log(s / best) ** 2, None) for s in sizes]  # best on a ridge
    level = [(s, 1.0, None) for s in sizes]
    assert not unresolved({"size": best, "points": curved})
    assert unresolved({"size": best, "points": shoulder})
    assert unresolved({"size": best, "points": level})
    assert unresolved({"size": best, "points": curved[:2]})     # too few near the optimum
    assert not unresolved({"size": best, "points": []})          # nothing to judge by
