"""What one diagnosis found: the contract between the workflow that computes it
(``workflow.Diagnosis.run``) and what consumes it, the report, its plots and augmented
scenarios (``report``), the suite (``suite``) and the command line (``cli``).

Everything is per record, in the order of the files given, unless it says otherwise. Signals
are in SI, as the records read them (``model.measured``). A residual is measured minus model
after the sensor's scale and bias are fitted within their tolerances, in the channel's unit;
an excess is mean square over samples and channels of residual / span minus the noise's
(dimensionless: a squared fraction of the channel's span, ``residuals.Problem.excess``).
"""
from __future__ import annotations

import dataclasses as dc
import typing

from ..model.measured import MeasuredData
from .decide import Thresholds
from .driving import Drive
from .residuals import Problem

Residuals = typing.Dict[str, object]      # channel -> residual samples (numpy array, SI)
Outputs = typing.Dict[str, object]        # evaluate.run_job's output: {"y": {signal: samples}, ...}


@dc.dataclass
class DiagnosisResult:
    records: typing.List[MeasuredData]    # the records read (t in s from 0, channels in SI)
    drives: typing.List[Drive]            # how the baseline runs each: scenario, inputs, --set
    problems: typing.List[Problem]        # channels compared, masks, spans, noise, n_eff
    thresholds: typing.List[Thresholds]   # the decision thresholds of each record's maneuver
    excess_threshold: typing.List[float]  # excess above which a gap is flagged (-, squared
                                          # fraction of span; thresholds[i].excess)
    calibration: dict                     # the threshold calibration used (decide)
    calibration_file: typing.Optional[str]  # the file it came from (None: packaged defaults)
    base_outputs: typing.List[Outputs]    # the baseline model's run on each record's grid
    final_outputs: typing.List[Outputs]   # the augmented model's (the baseline's if none named)
    residuals_before: typing.List[Residuals]   # of the baseline
    residuals_after: typing.List[Residuals]    # of the augmented model
    excess_before: typing.List[float]     # -, squared fraction of span
    excess_after: typing.List[float]      # -, the same with the named effects added
    windows: typing.List[typing.List[dict]]   # where the baseline's residual stands above noise
                                          # and nuisance: t0_s, t1_s, channel, regime, features
    isolability: dict                     # which candidates the channels can tell apart
                                          # (``isolability.table``)
    rounds: typing.List[dict]             # per round: screened, fitted candidates, the best
    model: tuple                          # the named effects: (effect, location, size in the
                                          # effect's size unit, ``effects.Effect.size_unit``)
    named_fits: dict                      # (effect, location) -> its fit (points, outputs...)
    uncertainty: typing.Optional[dict]    # the nuisance spread of the named sizes (or None)
    verdict: str                          # "named" | "none" | "unexplained" (``decide``)
    model_runs: int                       # model runs made (memoized ones included)
    derivative_evals: int                 # derivative evaluations of the runs made now
    wall_s: float                         # s, wall time of the diagnosis (records read to
                                          # the augmented model's runs)
    report: typing.Optional[dict] = None  # report.json's dict (``report.build``), once built
    nuisance_stated: bool = False         # the nuisance F was the user's (--nuisance)
    budget: typing.Optional[dict] = None  # the run budget, what was spent, what it left out
                                          # (``workflow.Budget.as_dict``)

    @property
    def nuisance(self) -> float:
        """The assumed nuisance F (-, fraction) the thresholds were set for."""
        return self.thresholds[0].nuisance

    def residuals_of(self, outputs: typing.List[Outputs]) -> typing.List[Residuals]:
        """The residuals of any run of the model on every record (a candidate's outputs)."""
        return [p.residuals(o["y"]) for p, o in zip(self.problems, outputs)]
