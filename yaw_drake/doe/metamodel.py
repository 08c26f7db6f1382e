"""A metamodel of one response over the design's probability coordinates (OpenTURNS), with
its error measured by K-fold cross-validation, and the P(exceed) it implies once that error is
counted.

Inputs are the unit-cube coordinates ``U`` of the design (each factor's CDF value, so the
inputs are independent Uniform(0, 1) under the fleet's distributions); the metamodel is a
function of ``U``, never of the physical values.

* ``kind="pce"`` (the default): a sparse polynomial chaos expansion, Legendre polynomials
  orthonormal for Uniform(0, 1), a hyperbolic (q-norm) truncation of the candidate basis
  beyond 4 inputs (``q`` 0.5: interactions of high order are admitted only at low degree;
  the full total-degree basis, q 1, up to 4 inputs), the terms chosen by
  LARS with the corrected leave-one-out error (``LeastSquaresMetaModelSelectionFactory``), and
  the total degree chosen by K-fold cross-validation: degrees 1, 2, ... are tried until the
  cross-validated Q2 has not improved for two degrees running, and the best is kept. Each fold
  refits the whole selection, so the Q2 is that of the procedure, not of one fitted surface.
  Robust on a noisy, partly discontinuous response (stick-slip): LARS keeps the few terms the
  data support and the cross-validated degree stops before the expansion fits the scatter.
  Measured on this machine (2 shared cores): 1,000 points in 14 dimensions, degree 4 with
  q 0.5 fits in about 2 s of CPU; q 1.0 takes 61 s at that degree for a worse Q2.
* ``kind="kriging"``: a Gaussian process (Matern 5/2, one length scale per input, constant
  trend, an estimated nugget for the run's own scatter), ``GaussianProcessFitter`` (maximum
  likelihood, Cobyla from several Latin hypercube starts within bounded length scales) then
  ``GaussianProcessRegression``. One maximum-likelihood fit took 151 s of CPU on 1,000 points
  in 14 dimensions (Q2 0.90 on the test function where the PCE reached 0.90 in 2 s), so the
  folds reuse the full fit's hyperparameters (a linear solve each; slightly optimistic).
  Meant for small designs: on the 60-run Monte Carlo it predicts better than the PCE (below).

``residual_sd`` is the root mean square of the K-fold prediction errors, ``q2`` is
``1 - SSE_cv / SS_tot``: both from predictions of runs the fit did not see.
"""
import dataclasses
import logging

import numpy as np
import openturns as ot
from scipy import special, stats

from ..errors import require

log = logging.getLogger(__name__)

KINDS = ("pce", "kriging")
Q_NORM = 0.5          # hyperbolic truncation beyond FULL_BASIS_DIMS inputs; measured (above)
FULL_BASIS_DIMS = 4   # up to this many inputs the full total-degree basis (q 1) is affordable;
#                       q 0.5 there biased Ishigami's ST(x1) to 0.545 (exact 0.558): it admits
#                       x1 * x3**4 only from degree 9 and x1**3 * x3**4 from 14
FOLDS = 5             # K-fold cross-validation; assumed: the usual 5 (bias/variance compromise)
MAX_DEGREE = 12       # the last total degree tried (Ishigami needs 10-12 at a few hundred runs)
MAX_DEGREE_MANY = 5   # ... beyond MANY_DIMS inputs: measured on the fleet survey (1,000 runs,
MANY_DIMS = 8         # 14 inputs, q 0.5): one LARS fit 1.7 s at degree 4, 11 s at 5, 20 s at
#                       8; 5-fold Q2 0.768 / 0.774 / 0.820 at 4 / 5 / 8, a search to degree
#                       10 took 740 s. The scatter model (below) carries what degree 5 misses.
SCATTER_DEGREE = 2    # the PCE of the squared cross-validated residuals (local scatter)
SCATTER_FLOOR = 0.1   # its variance kept >= this share of the mean squared residual; assumed:
#                       nowhere is a stick-slip response predicted to better than ~30 % of
#                       its average error
SCALE_BOUNDS = (0.05, 2.0)    # Kriging length scales; assumed: below 0.05 of a tolerance's
#                               range a fitted wiggle is the scatter, not the linkage
NUGGET_BOUNDS = (1e-8, 10.0)  # nugget factor (noise variance over the amplitude's); assumed
STARTS = 5                    # Kriging likelihood: Cobyla from 5 LHS starts (one start stopped
#                               in a local optimum on Ishigami: Q2 0.87 against 0.96)
PATIENCE = 2          # degrees without a better Q2 before the search stops


@dataclasses.dataclass
class Metamodel:
    kind: str
    n: int                    # runs used (NaN rows dropped)
    q2: float                 # cross-validated predictivity
    residual_sd: float        # RMS of the cross-validated errors (response units)
    settings: dict            # what was chosen (degree, q-norm, terms; or the covariance)
    result: object            # the OpenTURNS result (FunctionalChaosResult or KrigingResult)
    cv_history: list = dataclasses.field(default_factory=list)   # [{"degree", "q2"}] for pce
    scatter: object = None    # FunctionalChaosResult of the squared CV residuals, or None
    scatter_floor: float = 0.0

    def predict_sd(self, U) -> np.ndarray:
        """The local scatter at ``U``: the cross-validated residual's RMS where it is
        measured to vary (a low-degree PCE of the squared residuals), ``residual_sd``
        everywhere otherwise."""
        U = _unit(U, "metamodel.predict_sd", self.result_dim)
        if self.scatter is None:
            return np.full(len(U), float(self.residual_sd))
        v = np.asarray(self.scatter.getMetaModel()(ot.Sample(U))).ravel()
        return np.sqrt(np.maximum(v, self.scatter_floor))

    def predict(self, U) -> np.ndarray:
        U = _unit(U, "metamodel.predict", self.result_dim)
        return np.asarray(self.result.getMetaModel()(ot.Sample(U))).ravel()

    @property
    def result_dim(self) -> int:
        return int(self.settings["dimension"])


def _unit(U, where, dim=None):
    U = np.atleast_2d(np.asarray(U, dtype=float))
    require(U.ndim == 2, where, "U must be (runs, factors)")
    if dim is not None:
        require(U.shape[1] == dim, where, f"U has {U.shape[1]} columns, the fit {dim}")
    ok = np.isfinite(U)
    require(bool(np.all((U[ok] >= 0.0) & (U[ok] <= 1.0))), where,
            "U must lie in the unit cube [0, 1]^k (the design's probability coordinates)")
    return U


def _clean(U, y, where):
    U = _unit(U, where)
    y = np.asarray(y, dtype=float).ravel()
    require(len(y) == len(U), where, f"U has {len(U)} rows, y {len(y)}")
    ok = np.isfinite(y) & np.all(np.isfinite(U), axis=1)
    if not ok.all():
        log.info("%s: %d rows with NaN (failed runs) dropped", where, int((~ok).sum()))
    U, y = U[ok], y[ok]
    require(len(y) >= 2 * FOLDS, where, f"need at least {2 * FOLDS} finite runs, got {len(y)}")
    require(float(np.std(y)) > 0.0, where, "the response is constant: nothing to fit")
    return U, y


def fit_pce(U, y, degree, q=None):
    """Sparse PCE of total degree ``degree`` (hyperbolic q-norm truncation, LARS with the
    corrected leave-one-out error). Returns the OpenTURNS ``FunctionalChaosResult``."""
    k = U.shape[1]
    q = default_q(k) if q is None else q
    dist = ot.JointDistribution([ot.Uniform(0.0, 1.0)] * k)
    enum = ot.HyperbolicAnisotropicEnumerateFunction(k, q)
    basis = ot.OrthogonalProductPolynomialFactory([ot.LegendreFactory()] * k, enum)
    size = enum.getBasisSizeFromTotalDegree(int(degree))
    select = ot.LeastSquaresMetaModelSelectionFactory(ot.LARS(), ot.CorrectedLeaveOneOut())
    algo = ot.FunctionalChaosAlgorithm(ot.Sample(U), ot.Sample(y[:, None]), dist,
                                       ot.FixedStrategy(basis, size),
                                       ot.LeastSquaresStrategy(select))
    algo.run()
    return algo.getResult()


def _kriging(U, y, covariance=None, seed=0):
    k = U.shape[1]
    if covariance is None:
        covariance = ot.MaternModel([0.3] * k, [float(np.std(y))], 2.5)
        covariance.setNuggetFactor(0.1)
        covariance.activateNuggetFactor(True)
        optimize = True
    else:
        optimize = False
    fitter = ot.GaussianProcessFitter(ot.Sample(U), ot.Sample(y[:, None]), covariance,
                                      ot.ConstantBasisFactory(k).build())
    fitter.setOptimizeParameters(optimize)
    if optimize:                # length scales in the unit cube, nugget relative to amplitude
        fitter.setOptimizationBounds(ot.Interval([SCALE_BOUNDS[0]] * k + [NUGGET_BOUNDS[0]],
                                                 [SCALE_BOUNDS[1]] * k + [NUGGET_BOUNDS[1]]))
        ot.RandomGenerator.SetSeed(int(seed))
        starts = ot.LHSExperiment(ot.JointDistribution(
            [ot.Uniform(*SCALE_BOUNDS)] * k + [ot.Uniform(1e-6, 0.5)]), STARTS).generate()
        fitter.setOptimizationAlgorithm(ot.MultiStart(ot.Cobyla(), starts))
    fitter.run()
    algo = ot.GaussianProcessRegression(fitter.getResult())
    algo.run()
    return algo.getResult()


def _folds(n, seed):
    order = np.random.default_rng(seed).permutation(n)
    return np.array_split(order, FOLDS)


def _cv(U, y, seed, fitter):
    """Cross-validated predictions: each fold predicted by a fit on the others."""
    pred = np.empty_like(y)
    for test in _folds(len(y), seed):
        train = np.setdiff1d(np.arange(len(y)), test)
        res = fitter(U[train], y[train])
        pred[test] = np.asarray(res.getMetaModel()(ot.Sample(U[test]))).ravel()
    return pred


def _scores(y, pred):
    sse = float(np.sum((y - pred) ** 2))
    return 1.0 - sse / float(np.sum((y - y.mean()) ** 2)), float(np.sqrt(sse / len(y)))


def default_q(k) -> float:
    """The PCE's q-norm for k inputs: 1 (full total-degree basis) up to FULL_BASIS_DIMS."""
    return 1.0 if k <= FULL_BASIS_DIMS else Q_NORM


def fit(U, y, kind="pce", seed=0, max_degree=None, q=None) -> Metamodel:
    """Fit a metamodel of ``y`` over the unit-cube coordinates ``U`` (n, k); NaN rows are
    dropped. ``seed`` sets the folds; ``q`` the PCE's q-norm (None: ``default_q(k)``). See
    the module docstring for the settings."""
    where = "metamodel.fit"
    require(kind in KINDS, where, f"kind must be one of {KINDS}, got {kind!r}")
    U, y = _clean(U, y, where)
    n, k = U.shape
    if kind == "kriging":
        res = _kriging(U, y, seed=seed)
        cov = res.getCovarianceModel()
        q2, sd = _scores(y, _cv(U, y, seed, lambda a, b: _kriging(a, b, cov)))
        settings = {"dimension": k, "covariance": str(cov), "trend": "constant",
                    "folds": FOLDS, "cv": "hyperparameters of the full fit reused per fold"}
        return Metamodel("kriging", n, q2, sd, settings, res)
    q = default_q(k) if q is None else float(q)
    if max_degree is None:
        max_degree = MAX_DEGREE if k <= MANY_DIMS else MAX_DEGREE_MANY
    history, best = [], None
    for degree in range(1, int(max_degree) + 1):
        pred = _cv(U, y, seed, lambda a, b: fit_pce(a, b, degree, q))
        q2_d, sd_d = _scores(y, pred)
        history.append({"degree": degree, "q2": q2_d})
        if best is None or q2_d > best[1]:
            best = (degree, q2_d, sd_d, pred)
        elif degree - best[0] >= PATIENCE:
            break
    degree, q2, sd, pred = best
    res = fit_pce(U, y, degree, q)
    r2 = (y - pred) ** 2
    scatter = fit_pce(U, r2, SCATTER_DEGREE, q) if n >= 50 else None
    settings = {"dimension": k, "degree": degree, "q_norm": q, "basis": "Legendre",
                "selection": "LARS, corrected leave-one-out", "folds": FOLDS,
                "terms": int(res.getIndices().getSize()), "max_degree": int(max_degree),
                "scatter": None if scatter is None else
                f"PCE degree {SCATTER_DEGREE} of the squared CV residuals"}
    return Metamodel("pce", n, q2, sd, settings, res, history, scatter,
                     SCATTER_FLOOR * float(np.mean(r2)))


class Terms:
    """A PCE of ``fit_pce`` as its terms (coefficients, multi-indices), evaluated from each
    input's univariate orthonormal Legendre values (sqrt(2n+1) P_n(2u - 1): the basis of
    ``fit_pce`` for Uniform(0, 1) inputs). Where the inputs change one column at a time (the
    allocation moving one limit), each column's values are computed once and the prediction
    is a sum of products: milliseconds where the OpenTURNS function takes most of a second."""

    def __init__(self, result):
        self.coef = np.asarray(result.getCoefficients()).ravel()
        enum = result.getOrthogonalBasis().getEnumerateFunction()
        self.multi = np.array([list(enum(int(i))) for i in result.getIndices()], dtype=int)
        self.degree = int(self.multi.max()) if self.multi.size else 0

    def univariate(self, u) -> np.ndarray:
        z = 2.0 * np.asarray(u, float) - 1.0
        return np.column_stack([np.sqrt(2 * n + 1) * special.eval_legendre(n, z)
                                for n in range(self.degree + 1)])

    def evaluate(self, columns) -> np.ndarray:
        """The expansion at the points whose inputs' univariate values are ``columns``."""
        out = np.zeros(len(columns[0]))
        for c, alpha in zip(self.coef, self.multi):
            t = np.full(len(out), c)
            for i in np.flatnonzero(alpha):
                t = t * columns[i][:, alpha[i]]
            out += t
        return out


def exceed_probability(mu, sd, threshold, two_sided=True) -> np.ndarray:
    """P(|y| > threshold) (or P(y > threshold)) for y ~ N(mu, sd^2), elementwise."""
    p = stats.norm.sf((threshold - mu) / sd)
    return p + stats.norm.cdf((-threshold - mu) / sd) if two_sided else p


def p_exceed(meta: Metamodel, U, threshold, two_sided=True) -> float:
    """P(exceed) over the sample ``U`` (the fleet, as probability coordinates) by the
    metamodel, its error counted: at each x the response is taken as
    ``N(y_hat(x), residual_sd**2)`` and ``P(|y| > threshold | x)`` (or ``P(y > threshold)``)
    is averaged over the sample. The cross-validated residual covers both the metamodel's
    error and the run's own scatter (stick-slip), so a smooth surface does not claim the
    fleet is cleaner than the runs showed. With a residual of 0 this is the plain share."""
    mu = meta.predict(U)
    if float(meta.residual_sd) <= 0.0:
        hit = (np.abs(mu) > threshold) if two_sided else (mu > threshold)
        return float(np.mean(hit))
    return float(np.mean(exceed_probability(mu, meta.predict_sd(U), threshold, two_sided)))
