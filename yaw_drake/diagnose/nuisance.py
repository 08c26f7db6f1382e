"""Nuisance differences and the sensor model of ``synth`` (so that data never equals the baseline).

``perturbation(sc, F, seed)``: seeded ``--set`` strings moving each nuisance parameter of
``NUISANCES`` by a factor 1 + F u, u uniform in [-1, 1], independently (the physical
parameters a unit or an aircraft differs in from the nominal model, none of them an effect of
the library): the body inertias, the rod and attachment stiffnesses, the cable stiffness
(installation factor) and pretension, the feel-unit breakout and gradients, the PCU gains
(feedback gain and flow gain, or the ideal servo's time constant) and, in flight, the main
stability derivatives.

``Sensor``: what a channel's sensor does to the true signal s(t) at the sample times t_k:

    y_k = scale * s(t_k - lag_s) + bias + n_k,   n_k ~ N(0, (noise * span)^2),

then quantized to a step of span / 2^bits, where span = max - min of the true signal over the
record. ``--perturb F`` draws scale = 1 + F u and bias = F u * span / 4 per channel (seeded);
``--noise F`` sets noise = F on every channel (white, independent between samples and
channels). ``--set sensors.<column>.<field>=value`` sets a field on one channel (a lag, a
bias...): a sensor difference in no library, for decoys.
"""
from __future__ import annotations

import dataclasses as dc
import functools
import math

import numpy as np

from ..errors import InputError
from ..model.linkage import BODIES, JOINTS, make_linkage_plant
from ..systems.clearance import RigidConnection, RodEndClearance
from ..systems.pcu import HydraulicPcu, ThreeHydraulicPcus
from ..systems.servo import IdealServo

# the derivatives a flight-case tolerance moves (the lateral-directional ones that matter)
DERIVATIVES = ("C_y_beta", "C_y_dr", "C_l_beta", "C_l_p", "C_l_r", "C_n_beta", "C_n_r", "C_n_dr")


@functools.lru_cache(maxsize=1)
def joint_inertias() -> dict:
    """Body -> rotational inertia about its joint axis (kg m^2; the piston: mass, kg), from the
    SDF (the values ``linkage.inertia_overrides_kg_m2`` replaces)."""
    plant = make_linkage_plant()
    ctx = plant.CreateDefaultContext()
    out = {}
    for body, joint in zip(BODIES, JOINTS):
        m = plant.GetBodyByName(body).CalcSpatialInertiaInBodyFrame(ctx)
        if body == "pcu_piston":
            out[body] = float(m.get_mass())
            continue
        axis = np.asarray(plant.GetJointByName(joint).revolute_axis())
        out[body] = float(axis @ m.CalcRotationalInertia().CopyToFullMatrix3() @ axis)
    return out


def nuisances(sc) -> dict:
    """Nuisance name -> (scenario path, nominal value, 'scale' or 'inverse') for scenario ``sc``
    ('inverse': the path holds the reciprocal of the factor, as the cable installation factor)."""
    out = {}
    for body, value in joint_inertias().items():
        v = sc.linkage.inertia_overrides_kg_m2.get(body, value)
        out[f"inertia.{body}"] = (f"linkage.inertia_overrides_kg_m2.{body}", v, "scale")
    for rod in ("front", "summing", "input", "pcu_attachment"):
        c = getattr(sc.rods, rod)
        if isinstance(c, (RigidConnection, RodEndClearance)):
            out[f"stiffness.{rod}"] = (f"rods.{rod}.stiffness_N_per_m", c.stiffness_N_per_m,
                                       "scale")
    out["cables.stiffness"] = ("cables.installation_factor", sc.cables.installation_factor,
                               "inverse")
    out["cables.pretension"] = ("cables.pretension_N", sc.cables.pretension_N, "scale")
    for f in ("breakout_N", "push_gradient_N_per_m", "pull_gradient_N_per_m"):
        out[f"feel.{f}"] = (f"feel.{f}", getattr(sc.feel, f), "scale")
    a = sc.actuator
    if isinstance(a, (HydraulicPcu, ThreeHydraulicPcus)):
        for f in ("feedback_gain", "port_width_m"):
            out[f"pcu.{f}"] = (f"actuator.hydraulics.{f}", getattr(a.hydraulics, f), "scale")
    elif isinstance(a, IdealServo):
        out["pcu.time_constant_s"] = ("actuator.time_constant_s", a.time_constant_s, "scale")
    if sc.flight_case != "ground":
        for d in DERIVATIVES:
            out[f"aircraft.{d}"] = (f"aircraft_derivative_factors.{d}",
                                    sc.aircraft_derivative_factors.get(d, 1.0), "scale")
    return out


def perturbation(sc, fraction: float, seed: int) -> tuple:
    """(``--set`` strings, {nuisance: factor}) moving every nuisance of ``sc`` by 1 + F u."""
    if fraction <= 0:
        return [], {}
    rng = np.random.default_rng([int(seed), 7])
    sets, factors = [], {}
    for name, (path, value, kind) in sorted(nuisances(sc).items()):
        k = 1.0 + fraction * rng.uniform(-1.0, 1.0)
        factors[name] = k
        sets.append(f"{path}={(value / k if kind == 'inverse' else value * k)!r}")
    return sets, factors


@dc.dataclass
class Sensor:
    """One channel's sensor (module doc): y = scale * s(t - lag) + bias + noise, quantized."""
    scale: float = 1.0          # -
    bias: float = 0.0           # channel unit
    lag_s: float = 0.0          # s, pure delay
    noise: float = 0.0          # standard deviation as a fraction of the channel's span
    bits: int = 12              # quantization step = span / 2^bits (0: none)

    def measure(self, t, s_of_t, span, rng) -> np.ndarray:
        y = self.scale * s_of_t(np.asarray(t) - self.lag_s) + self.bias
        if self.noise > 0:
            y = y + rng.normal(0.0, self.noise * span, len(y))
        if self.bits and span > 0:
            q = span / 2.0 ** self.bits
            y = np.round(y / q) * q
        return y


def sensors(columns, noise: float, perturb: float, seed: int, spans: dict, sets=(),
            bits: int = 12) -> dict:
    """Column -> Sensor: ``--noise`` on each, ``--perturb`` scale and bias (seeded), then the
    ``sensors.<column>.<field>=value`` strings of ``sets``."""
    rng = np.random.default_rng([int(seed), 11])
    out = {}
    for c in sorted(columns):
        s = Sensor(noise=noise, bits=bits)
        if perturb > 0:
            s.scale = 1.0 + perturb * rng.uniform(-1.0, 1.0)
            s.bias = perturb * rng.uniform(-1.0, 1.0) * spans.get(c, 0.0) / 4.0
        out[c] = s
    fields = {f.name: f.type for f in dc.fields(Sensor)}
    for text in sets:
        key, _, value = text.partition("=")
        parts = key.split(".")
        where = f"--set {key}"
        if len(parts) != 3:
            raise InputError(where, "expected sensors.<column>.<field>=value")
        _, col, field = parts
        if col not in out:
            raise InputError(where, f"no channel {col!r} in this record (channels: "
                                    f"{', '.join(sorted(out))})")
        if field not in fields:
            raise InputError(where, f"unknown sensor field {field!r} (known: {', '.join(fields)})")
        try:
            v = float(value)
        except ValueError:
            raise InputError(where, f"{value!r} is not a number") from None
        if not math.isfinite(v):
            raise InputError(where, f"{value!r} is not a finite number")
        if field in ("lag_s", "noise", "bits") and v < 0:
            raise InputError(where, f"must be >= 0, got {v:g}")
        setattr(out[col], field, int(v) if field == "bits" else v)
    return out
