"""The fleet's tolerances as distributions (the ``fleet:`` block of a study factor): what a part
is when new, how it drifts in service, and the inspection or acceptance limit that sends it
back to new.

```yaml
- name: summing_clearance
  paths: [rods.summing.clearance_m]
  unit: m
  fleet:
    new: {type: uniform, low: 5.08e-6, high: 6.604e-5}     # per joint (sec. 4.3.3.1)
    wear: {type: lognormal, median: 1.0e-5, p95: 3.0e-5}  # per joint per inspection interval
    joints: 4                          # the factor is the sum over 4 joints (a lumped clearance)
    limit: {side: upper, from: 1.27e-4, floor: 2.54e-5}    # per joint
    source: "new: sec. 4.3.3.1; wear and limit: assumed, ..."
```

The model of one part (one joint of a lumped clearance, one friction location, one valve, one
cable run), the same for every factor:

* installed new, its value drawn from ``new`` restricted to the limit (a part outside the limit
  is not fitted: an acceptance limit below the new-part range is a selective fit);
* in service it drifts by its own rate each inspection interval (``wear``, drawn once per part:
  some rod ends wear fast, most slowly), up for ``side: upper``, down for ``side: lower`` (a
  cable's pretension is lost, not gained);
* at each inspection a part beyond the limit is replaced by a new one;
* the fleet's value is the part's at a random moment of an interval (the inspection passed,
  a uniform fraction of one interval's drift since).

The fleet's distribution is the steady state of that renewal process, simulated for a
population (``POPULATION`` parts, ``INTERVALS`` intervals, a fixed seed), and read through
its empirical quantile function: ``ppf(u, limit)``. Without ``wear`` a part never changes and
the limit only truncates the new-part distribution (an acceptance test). Without ``limit`` and
without ``wear`` the factor is a plain part tolerance (its distribution is ``new``).

Distributions (``new``, ``wear``): ``uniform {low, high}``, ``loguniform {low, high}``,
``normal {mean, sd}``, ``lognormal {median, p95}`` (or ``{median, sigma}``, sigma of ln),
``triangular {low, mode, high}``. Values are SI, as the factor's paths take them.
"""
import dataclasses as dc
import math
import zlib

import numpy as np
from scipy import stats

from ..errors import InputError

POPULATION = 20000       # parts simulated per factor (quantile error ~ 1/sqrt(n) in probability)
INTERVALS = 40           # inspection intervals simulated (steady state after ~10, measured)
SEED = 20261218          # the population's seed: a factor's distribution is a fixed function
KINDS = {"uniform": ("low", "high"), "loguniform": ("low", "high"), "normal": ("mean", "sd"),
         "lognormal": ("median", "p95", "sigma"), "triangular": ("low", "mode", "high")}
Z95 = 1.6448536269514722


def distribution(spec, where):
    """A frozen scipy distribution from a ``{type: ..., ...}`` mapping (InputError naming the
    field otherwise)."""
    if not isinstance(spec, dict) or "type" not in spec:
        raise InputError(where, f"expected a mapping with type: ({', '.join(KINDS)}), got {spec!r}")
    kind = spec["type"]
    if kind not in KINDS:
        raise InputError(f"{where}.type", f"unknown distribution {kind!r} "
                         f"(known: {', '.join(KINDS)})")
    p = {k: v for k, v in spec.items() if k != "type"}
    for k, v in p.items():
        if k not in KINDS[kind]:
            raise InputError(f"{where}.{k}", f"not a parameter of {kind} "
                             f"({', '.join(KINDS[kind])})")
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
            raise InputError(f"{where}.{k}", f"expected a number, got {v!r}")

    def need(*names):
        missing = [n for n in names if n not in p]
        if missing:
            raise InputError(where, f"{kind} needs {', '.join(missing)}")
        return [float(p[n]) for n in names]

    if kind in ("uniform", "loguniform"):
        lo, hi = need("low", "high")
        if not lo < hi or (kind == "loguniform" and lo <= 0):
            raise InputError(where, f"{kind} needs 0 {'<' if kind == 'loguniform' else ''}"
                             f" low < high, got {lo}, {hi}".replace("0  ", ""))
        return (stats.uniform(lo, hi - lo) if kind == "uniform" else stats.loguniform(lo, hi))
    if kind == "normal":
        mean, sd = need("mean", "sd")
        if sd <= 0:
            raise InputError(f"{where}.sd", f"must be > 0, got {sd}")
        return stats.norm(mean, sd)
    if kind == "lognormal":
        (median,) = need("median")
        if "sigma" in p:
            sigma = float(p["sigma"])
        else:
            (p95,) = need("p95")
            if not p95 > median:
                raise InputError(f"{where}.p95", f"must be above the median {median}, got {p95}")
            sigma = math.log(p95 / median) / Z95
        if median <= 0 or sigma <= 0:
            raise InputError(where, f"lognormal needs median > 0 and sigma > 0, got {median}, "
                             f"{sigma}")
        return stats.lognorm(s=sigma, scale=median)
    lo, mode, hi = need("low", "mode", "high")
    if not lo <= mode <= hi or lo == hi:
        raise InputError(where, f"triangular needs low <= mode <= high, got {lo}, {mode}, {hi}")
    return stats.triang((mode - lo) / (hi - lo), loc=lo, scale=hi - lo)


@dc.dataclass
class Limit:
    side: str = "upper"       # upper: a part above it is replaced; lower: below it (re-rigged)
    from_: float = math.nan   # the limit in force today (the survey's)
    floor: float = math.nan   # the tightest the allocation may go
    unit: str = ""            # the manual's unit for the report (lbf, in...); values are SI

    def beyond(self, x, limit):
        return x > limit if self.side == "upper" else x < limit

    def relative(self, to: float) -> float:
        """How far ``to`` tightens from ``from`` toward ``floor`` (0 none, 1 the floor)."""
        return (self.from_ - to) / (self.from_ - self.floor)


@dc.dataclass
class Tolerance:
    """One factor's fleet model (module docstring)."""
    name: str
    new: object                       # frozen scipy distribution
    wear: object = None               # frozen scipy distribution of drift per interval, or None
    joints: int = 1
    limit: Limit = None
    source: str = ""
    spec: dict = dc.field(default_factory=dict)    # as written (the report and the hash)
    # populations by limit: the allocation asks for the same ones many times
    _pops: dict = dc.field(default_factory=dict, repr=False, compare=False)

    @property
    def limited(self) -> bool:
        return self.limit is not None

    def default_limit(self):
        return None if self.limit is None else self.limit.from_

    def population(self, limit=None) -> np.ndarray:
        """The fleet's values (sorted) at ``limit`` (default the limit in force)."""
        limit = self.default_limit() if limit is None else float(limit)
        if limit not in self._pops:
            rng = np.random.default_rng([SEED, zlib.crc32(self.name.encode())])
            self._pops[limit] = np.sort(simulate_population(self, limit, POPULATION, rng))
        return self._pops[limit]

    def ppf(self, u, limit=None) -> np.ndarray:
        """Values at probabilities ``u`` (the empirical quantile function of the population)."""
        pop = self.population(limit)
        return np.quantile(pop, np.clip(np.asarray(u, float), 0.0, 1.0), method="linear")

    def cdf(self, x, limit=None) -> np.ndarray:
        """Probability coordinates of values ``x`` in the fleet's distribution at ``limit``."""
        pop = self.population(limit)
        grid = (np.arange(len(pop)) + 0.5) / len(pop)
        return np.interp(np.asarray(x, float), pop, grid, left=0.0, right=1.0)

    def support(self, limit=None):
        pop = self.population(limit)
        return float(pop[0]), float(pop[-1])


def _draw_new(tol: Tolerance, limit, n, rng):
    """New parts inside the limit (the new distribution truncated by inverse transform)."""
    lo, hi = 0.0, 1.0
    if limit is not None and math.isfinite(limit):
        c = float(tol.new.cdf(limit))
        if tol.limit.side == "upper":
            hi = c
        else:
            lo = c
    return tol.new.ppf(lo + (hi - lo) * rng.random(n))


def simulate_population(tol: Tolerance, limit, n: int, rng) -> np.ndarray:
    """``n`` fleet values of the factor (module docstring): for each of its ``joints`` parts,
    ``INTERVALS`` intervals of drift and inspection, then a random time within one more."""
    total = np.zeros(n)
    for _ in range(tol.joints):
        v = _draw_new(tol, limit, n, rng)
        if tol.wear is None:
            total += v
            continue
        sign = 1.0 if tol.limit.side == "upper" else -1.0
        rate = tol.wear.rvs(size=n, random_state=rng)
        for _ in range(INTERVALS):
            v = v + sign * rate
            bad = tol.limit.beyond(v, limit)
            if bad.any():
                k = int(bad.sum())
                v[bad] = _draw_new(tol, limit, k, rng)
                rate[bad] = tol.wear.rvs(size=k, random_state=rng)
        total += v + sign * rate * rng.random(n)
    return total


def parse(spec, name: str, where: str) -> Tolerance:
    """A factor's ``fleet:`` mapping, checked (InputError naming the key)."""
    if not isinstance(spec, dict):
        raise InputError(where, f"expected a mapping (new, wear, joints, limit, source), got "
                         f"{spec!r}")
    known = {"new", "wear", "joints", "limit", "source"}
    for k in spec:
        if k not in known:
            raise InputError(f"{where}.{k}", f"unknown key (known: {', '.join(sorted(known))})")
    if "new" not in spec:
        raise InputError(where, "needs new: the distribution of a new part")
    new = distribution(spec["new"], f"{where}.new")
    wear = None if spec.get("wear") is None else distribution(spec["wear"], f"{where}.wear")
    joints = spec.get("joints", 1)
    if not isinstance(joints, int) or isinstance(joints, bool) or joints < 1:
        raise InputError(f"{where}.joints", f"expected a whole number >= 1, got {joints!r}")
    limit = None
    if spec.get("limit") is not None:
        lim = spec["limit"]
        if not isinstance(lim, dict):
            raise InputError(f"{where}.limit", f"expected {{side, from, floor}}, got {lim!r}")
        for k in lim:
            if k not in ("side", "from", "floor", "unit"):
                raise InputError(f"{where}.limit.{k}", "unknown key (side, from, floor, unit)")
        side = lim.get("side", "upper")
        if side not in ("upper", "lower"):
            raise InputError(f"{where}.limit.side", f"expected upper or lower, got {side!r}")
        try:
            frm, floor = float(lim["from"]), float(lim["floor"])
        except (KeyError, TypeError, ValueError):
            raise InputError(f"{where}.limit", "needs from (the limit in force) and floor "
                             "(the tightest allowed), numbers") from None
        tighter = floor < frm if side == "upper" else floor > frm
        if not tighter:
            raise InputError(f"{where}.limit.floor", f"must be tighter than from ({frm:g}) on "
                             f"the {side} side, got {floor:g}")
        lo, hi = new.support()
        if (side == "upper" and not floor > lo) or (side == "lower" and not floor < hi):
            raise InputError(f"{where}.limit.floor", f"{floor:g} leaves no new part inside "
                             f"the limit (new parts span {lo:g}..{hi:g})")
        limit = Limit(side, frm, floor, str(lim.get("unit", "")))
    if wear is not None and limit is None:
        raise InputError(f"{where}.wear", "a part that wears needs the limit it is "
                         "replaced at (limit: {side, from, floor}), or it grows without bound")
    if wear is not None and wear.support()[0] < 0:
        raise InputError(f"{where}.wear", "drift per interval must be non-negative "
                         "(side says its direction)")
    return Tolerance(name, new, wear, joints, limit, str(spec.get("source", "")), dict(spec))
