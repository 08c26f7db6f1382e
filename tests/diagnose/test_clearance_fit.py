"""The size search of one candidate (``fitting.fit_candidate``) and its start from the screening
(``fitting.combine``), on the front rod-end clearance whose fits were 26-27 % off.

The cost of a front clearance on a pedal release is smooth and has one minimum in the size (the
profile below); the error came from the search: a start 5-9x too small (the signature scaled
onto a residual whose sensor calibration had taken most of it up) and a factor-2 walk from there
that spent the 5 runs of the budget before any refinement, so the fit was the best point of a
factor-2 grid. Now the start is the minimum along the calibrated residual's secant and each step
a Gauss-Newton step on the residual vectors, bracketed, with golden-section steps where the
model misses."""
import math

import numpy as np
import pytest

from yaw_drake.diagnose import fitting as F
from yaw_drake.diagnose.evaluate import run_job
from yaw_drake.diagnose.residuals import Problem
from yaw_drake.diagnose.synth import synth
from yaw_drake.diagnose.workflow import Diagnosis, Options, diagnose

KEY = "rod_end_backlash@front"
EFFECT, LOCATION = "rod_end_backlash", "front"
NOISE, NUISANCE = 0.01, 0.03     # the acceptance records' levels (diagnose is not told them)
HIDDEN = 8.0e-4    # m; on this record (seed 10) the factor-2 walk from the screening's start
                   # (0.146 mm) fitted 0.586 mm (-27 %)
NAMED = 1.5e-3     # m; a clearance whose gap (0.030) stands above this noise's floor (0.019):
                   # below it the diagnosis names nothing, whatever the fit


def _record(tmp_path_factory, size, seed):
    path, _ = synth("pedal_release", tmp_path_factory.mktemp("clearance") / "rec.csv",
                    hides=[f"rod_end_backlash:clearance_m={size},location=front"],
                    noise=NOISE, perturb=NUISANCE, seed=seed)
    return path


def test_front_clearance_named_within_15_percent(tmp_path_factory):
    rep = diagnose([_record(tmp_path_factory, NAMED, 12)],
                   options=Options(workers=0, progress=False))
    named = {e["key"]: e for e in rep["missing_effects"]}
    assert rep["verdict"] == "named", rep["verdict"]
    assert list(named) == [KEY]
    c = named[KEY]["parameters"]["clearance_m"]
    assert abs(c / NAMED - 1.0) < 0.15, c
    lo, hi = named[KEY]["interval_95"]["clearance_m"]
    assert lo <= NAMED <= hi, (lo, hi)
    assert rep["cost"]["model_runs"] <= 50


def test_round_fit_lands_on_the_records_cost_minimum(tmp_path_factory):
    """The round's fit of the front clearance as the workflow runs it (the signature at its
    screening size, the start from ``combine``, ``fit_budget`` runs) on the record where it was
    27 % off: the cost along the size has one minimum on a grid of 8 sizes 8 % apart, and the
    fit lands within a grid step of it, within 15 % of the truth."""
    d = Diagnosis([_record(tmp_path_factory, HIDDEN, 10)], Options(workers=0, progress=False))
    base = [run_job(c.job(())) for c in d.cases]
    for p, o in zip(d.problems, base):
        p.set_n_eff(p.residuals(o["y"]))
    ref = F.signature_size(EFFECT, KEY, d.detection)
    sig = [run_job(c.job(((EFFECT, LOCATION, ref),))) for c in d.cases]
    e0 = [p.excess(p.residuals(o["y"])) for p, o in zip(d.problems, base)]
    q = F.combine([F.predict(c, b["y"], s["y"]) for c, b, s in zip(d.cases, base, sig)], e0,
                  d.tau)
    start = ref * min(max(q["alpha"], 0.1), 10.0)
    assert abs(math.log(start / HIDDEN)) < math.log(1.5), start
    budget = Options().fit_budget
    r = F.fit_candidate(F.FitTask(d.cases, (), EFFECT, LOCATION, start, known=[(ref, sig)],
                                  budget=budget))
    assert r["runs"] <= budget
    grid = np.geomspace(6.0e-4, 1.05e-3, 8)
    J = [F.score(d.cases, [run_job(c.job(((EFFECT, LOCATION, s),))) for c in d.cases])[0]
         for s in grid]
    i = int(np.argmin(J))
    assert 0 < i < len(grid) - 1, J                       # bracketed inside the grid
    assert all(np.diff(J[:i + 1]) < 0) and all(np.diff(J[i:]) > 0), J    # one minimum
    assert abs(math.log(r["size"] / grid[i])) < math.log(grid[1] / grid[0]), (r["size"], grid)
    assert abs(r["size"] / HIDDEN - 1.0) < 0.15, r["size"]


# ---------------------------------------------------------------------------
# the search on a synthetic dead band (no simulation): a play operator on a decaying
# oscillation, measured with a sensor scale error and noise
T = np.linspace(0.0, 3.0, 601)
X = 4.0e-3 * np.sin(2.0 * math.pi * 0.8 * T) * np.exp(-0.3 * T)
TRUE = 8.0e-4


def _play(c):
    y, yk = np.empty_like(X), 0.0
    for i, x in enumerate(X):
        yk = min(max(yk, x - 0.5 * c), x + 0.5 * c)
        y[i] = yk
    return y


def _outputs(size):
    y = _play(size)
    return {"pos": y, "force": 2.0e3 * (X - y) + 5.0 * np.gradient(X, T)}


class _Case:
    """A fake Case: its job is the candidate's size, run by ``_run``."""

    def __init__(self):
        rng = np.random.default_rng(0)
        meas = {}
        for k, v in _outputs(TRUE).items():
            meas[k] = v + 0.002 * np.ptp(v) * rng.standard_normal(len(T))
        meas["pos"] = 1.02 * meas["pos"]
        spans = {k: float(np.ptp(v)) for k, v in meas.items()}
        ch = list(meas)
        self.problem = Problem(T, ch, meas, {k: np.ones(len(T), bool) for k in ch},
                               {k: 0.002 * spans[k] for k in ch}, spans)
        self.problem.set_n_eff(self.problem.residuals(_outputs(0.0)))

    def job(self, model, tag="", extra=False):
        return model[-1][2]


def _run(size):
    return {"y": _outputs(size), "evals": 1}


@pytest.fixture
def fake(monkeypatch):
    monkeypatch.setattr(F, "run_job", _run)
    case = _Case()
    grid = np.geomspace(3.0e-4, 2.0e-3, 241)
    J = [F.score([case], [_run(s)])[0] for s in grid]
    return case, float(grid[int(np.argmin(J))])


def _fit(case, start, known=(), budget=5):
    return F.fit_candidate(F.FitTask([case], (), "rod_end_backlash", "front", start,
                                     known=list(known), budget=budget))


def test_search_from_the_screening_start_reaches_the_minimum(fake):
    case, best = fake
    ref = 3.0e-4
    q = F.combine([F.predict(case, _outputs(0.0), _outputs(ref))],
                  [1.0], [1.0])
    start = q["alpha"] * ref
    assert abs(math.log(start / best)) < math.log(1.5), (start, best)
    r = _fit(case, start, known=[(ref, [_run(ref)])])
    assert r["runs"] <= 5
    assert abs(r["size"] / best - 1.0) < 0.03, (r["size"], best)


@pytest.mark.parametrize("factor", [0.2, 5.0])
def test_search_from_a_start_far_off_still_gets_within_5_percent(fake, factor):
    """Five runs from 5x too small or too large (the old factor-2 walk stopped on a grid point
    up to 41 % off)."""
    case, best = fake
    r = _fit(case, factor * best, known=[(3.0e-4, [_run(3.0e-4)])])
    assert r["runs"] <= 5
    assert abs(r["size"] / best - 1.0) < 0.05, (r["size"], best)


def test_model_step_solves_a_residual_linear_in_the_size():
    rng = np.random.default_rng(1)
    a, rest = rng.standard_normal(50), rng.standard_normal(50)
    rest -= a * (a @ rest) / (a @ a)                 # the part no size explains
    v = lambda c: a * (c - 7.0e-4) + 0.1 * rest      # noqa: E731
    u = F.model_step([2.0e-4, 3.0e-4], [v(2.0e-4), v(3.0e-4)], math.log(1e-5), math.log(4e-3))
    assert math.exp(u) == pytest.approx(7.0e-4, rel=0.01)     # from one side, two points


def test_points_rescaled_to_new_effective_sample_sizes():
    pts = [(1e-4, -100.0, [0.0]), (2e-4, -120.0, [0.0])]
    assert [J for _, J, _ in F.rescaled(pts, 1000.0, 1500.0)] == [-150.0, -180.0]
    assert F.rescaled(pts, None, 1500.0) == pts
