"""Design generators, from the libraries the field uses (no generator written here):

* two-level full factorial: ``pyDOE3.fracfact`` with every factor a base letter, which gives
  the standard order of the thesis' Tables 5.3/5.4 (first factor slowest, last fastest);
* fractional factorial: ``pyDOE3.fracfact`` from generators ("a b c abc") or
  ``pyDOE3.fracfact_by_res`` (the smallest design of a resolution); the alias structure is
  ``pyDOE3.fracfact_aliasing``'s, the defining relation and resolution are read off the design
  (every product of factor columns that is constant is a word);
* Plackett-Burman screening: ``pyDOE3.pbdesign``;
* Latin hypercube and (scrambled) Sobol sequence: ``scipy.stats.qmc``; Saltelli's sample for
  Sobol indices: ``SALib.sample.sobol``.

``generate(design, factors)`` returns the coded matrix (-1/+1 for two-level designs, the unit
cube for sampled ones), each run's factor values and a description of the design.
"""
import dataclasses as dc
import itertools
import logging
import string
import warnings

import numpy as np

from ..errors import InputError

log = logging.getLogger(__name__)


@dc.dataclass
class DesignMatrix:
    coded: np.ndarray          # runs x factors: -1/+1 (two-level) or in [0, 1] (sampled)
    values: list               # per run: {factor name: value}
    info: dict                 # type, runs, resolution, aliases, ...


def defining_relation(coded: np.ndarray, letters=None) -> list:
    """Words of the defining relation of a two-level design: every product of two or more
    factor columns that is constant over the runs ("abcd", "-abd" when it is -1)."""
    n, k = coded.shape
    letters = letters or string.ascii_lowercase[:k]
    words = []
    for size in range(2, k + 1):
        for combo in itertools.combinations(range(k), size):
            col = np.prod(coded[:, combo], axis=1)
            if np.all(col == col[0]):
                w = "".join(letters[i] for i in combo)
                words.append(w if col[0] > 0 else "-" + w)
    return words


def resolution_of(words) -> int:
    """The length of the shortest word (0: a full factorial has none)."""
    return min((len(w.lstrip("-")) for w in words), default=0)


ROMAN = {0: "full", 1: "I", 2: "II", 3: "III", 4: "IV", 5: "V", 6: "VI", 7: "VII", 8: "VIII"}


def full_factorial(k: int) -> np.ndarray:
    import pyDOE3
    return pyDOE3.fracfact(" ".join(string.ascii_lowercase[:k]))


def fractional_factorial(k: int, generators: str = "", resolution: int = 0, where="design"):
    import pyDOE3
    if generators:
        gens = generators.split()
        if len(gens) != k:
            raise InputError(f"{where}.generators", f"{len(gens)} generator words for {k} factors "
                             f"(one per factor: base letters and products, e.g. 'a b c abc')")
        try:
            return pyDOE3.fracfact(generators)
        except (ValueError, IndexError, KeyError) as e:
            raise InputError(f"{where}.generators", f"pyDOE3 rejects {generators!r}: {e}") from None
    if resolution:
        try:
            return pyDOE3.fracfact_by_res(k, resolution)
        except ValueError as e:
            raise InputError(f"{where}.resolution", f"pyDOE3.fracfact_by_res({k}, {resolution}): "
                             f"{e} (it builds designs from base letters only; give "
                             f"generators instead)") from None
    raise InputError(where, "a fractional_factorial needs generators or resolution")


def plackett_burman(k: int) -> np.ndarray:
    import pyDOE3
    return pyDOE3.pbdesign(k)


def alias_structure(coded: np.ndarray, names) -> dict:
    """Defining relation, resolution and alias chains (pyDOE3.fracfact_aliasing) of a two-level
    design, the factors lettered a, b, c... in order."""
    import pyDOE3
    k = coded.shape[1]
    letters = string.ascii_lowercase[:k]
    words = defining_relation(coded, letters)
    res = resolution_of(words)
    info = {"letters": dict(zip(letters, names)), "defining_relation": ["I = " + " = ".join(words)]
            if words else [], "resolution": res, "resolution_roman": ROMAN.get(res, str(res))}
    if words and k <= 12:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            alias_map, _ = pyDOE3.fracfact_aliasing(coded)
        # the chains that involve main effects or two-factor interactions: what an analyst reads
        info["aliases"] = [a for a in alias_map if "=" in a and
                           min(len(t.strip()) for t in a.split("=")) <= 2]
    return info


def pb_correlations(coded: np.ndarray, names) -> dict:
    """Plackett-Burman: the largest |correlation| of a main-effect column with a two-factor
    interaction column (partial aliasing: not 0 or 1 as in a regular fraction)."""
    k = coded.shape[1]
    worst, pair = 0.0, None
    for i in range(k):
        for a, b in itertools.combinations([j for j in range(k) if j != i], 2):
            c = abs(float(np.mean(coded[:, i] * coded[:, a] * coded[:, b])))
            if c > worst:
                worst, pair = c, (names[i], f"{names[a]}:{names[b]}")
    return {"max_main_vs_2fi_correlation": worst, "pair": pair}


def unit_sample(kind: str, k: int, n: int, seed: int, second_order=False) -> np.ndarray:
    """Points in the unit cube: latin_hypercube, sobol_sequence (scrambled) or saltelli."""
    from scipy.stats import qmc
    if kind == "latin_hypercube":
        return qmc.LatinHypercube(d=k, seed=seed).random(n)
    if kind == "sobol_sequence":
        if n & (n - 1):
            log.warning("a Sobol sequence keeps its balance at powers of 2; %d samples taken "
                        "anyway", n)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return qmc.Sobol(d=k, scramble=True, seed=seed).random(n)
    if kind == "saltelli":
        from SALib.sample import sobol as sobol_sample
        problem = {"num_vars": k, "names": [f"x{i}" for i in range(k)], "bounds": [[0, 1]] * k}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return sobol_sample.sample(problem, n, calc_second_order=second_order, seed=seed)
    raise ValueError(kind)


def scale_unit(u: np.ndarray, factors, limits=None) -> np.ndarray:
    """Unit-cube samples to factor values (linear, or uniform in log10 for scale: log; a fleet
    factor through its distribution's quantile function at ``limits[name]``, default the
    limit in force: ``doe.tolerances``)."""
    out = np.empty_like(u, dtype=float)
    limits = limits or {}
    for j, f in enumerate(factors):
        if getattr(f, "tolerance", None) is not None:
            out[:, j] = f.tolerance.ppf(u[:, j], limits.get(f.name))
            continue
        lo, hi = (float(v) for v in f.range)
        if f.scale == "log":
            out[:, j] = 10 ** (np.log10(lo) + u[:, j] * (np.log10(hi) - np.log10(lo)))
        else:
            out[:, j] = lo + u[:, j] * (hi - lo)
    return out


def generate(design, factors, where="design", limits=None) -> DesignMatrix:
    """The runs of ``design`` (a ``study.Design``) over ``factors`` (``study.Factor``);
    ``limits``: a fleet factor's limits other than those in force (``doe.tolerances``)."""
    k = len(factors)
    names = [f.name for f in factors]
    kind = design.type
    info = {"type": kind, "factors": names}
    if kind in ("full_factorial", "fractional_factorial", "plackett_burman"):
        if kind == "full_factorial":
            coded = full_factorial(k)
        elif kind == "fractional_factorial":
            coded = fractional_factorial(k, design.generators, design.resolution, where)
        else:
            coded = plackett_burman(k)
        coded = np.asarray(coded, dtype=float)
        if kind == "plackett_burman":
            info.update(pb_correlations(coded, names))
        else:
            info.update(alias_structure(coded, names))
        if design.generators:
            info["generators"] = design.generators
        values = [{f.name: f.levels[0 if c < 0 else 1] for f, c in zip(factors, row)}
                  for row in coded]
    else:
        coded = unit_sample(kind, k, design.samples, design.seed, design.second_order)
        vals = scale_unit(coded, factors, limits)
        values = [{f.name: float(v) for f, v in zip(factors, row)} for row in vals]
        info.update({"samples": design.samples, "seed": design.seed})
        if kind == "saltelli":
            info["second_order"] = design.second_order
        if limits:
            info["limits"] = dict(limits)
    info["runs"] = len(values)
    return DesignMatrix(coded, values, info)
