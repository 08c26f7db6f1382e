"""Dutch-roll analysis helpers: modes of a linear(ized) system, log decrement,
yaw-damper gain sweep.

* ``lateral_modes(A)`` (from ``systems.aircraft``): heading, spiral, roll and Dutch-roll
  eigenvalues of the 5-state aircraft matrix.
* ``dutch_roll_mode(A)``: the Dutch-roll eigenvalue of any augmented system whose first
  five states are the aircraft's (the complex mode with the largest sideslip share).
* ``dutch_roll_of(diagram, context)``: the Dutch roll of a whole closed-loop diagram,
  linearized by finite differences (``engine.linearize.jacobian``).
* ``log_decrement(t, y)``: zeta and wn estimated from a simulated oscillation.
* ``yaw_damper_loop`` / ``gain_sweep``: the yaw-damper loop closed around the aircraft with
  an ideal rudder actuator, rudder = ratio4 * x_yd / horn_radius (the integrator's kinematics).
"""
from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (Adder, ConstantVectorSource, Demultiplexer, Gain,
                                        LogVectorOutput, Multiplexer)

from ..engine.linearize import jacobian, zeta_wn
from ..systems.aircraft import dimensional_matrices, flight_case, make_aircraft
from ..systems.yaw_damper import YawDamperBlock, linearize_yaw_damper

RATIO4 = 0.532855          # m/m, PCU command per yaw-damper input (App. E, Table E.1)
HORN_RADIUS_M = 0.10437    # m, PCU command to rudder kinematic gain 1/0.10437 rad/m (integrator)
RUDDER_PER_YD = RATIO4 / HORN_RADIUS_M   # rad of rudder per m of yaw-damper actuator


def dutch_roll_mode(A, beta_index: int = 0) -> complex:
    """The oscillatory eigenvalue (imag > 0) whose eigenvector has the largest sideslip share."""
    ev, vec = np.linalg.eig(np.asarray(A, dtype=float))
    best, score = None, -1.0
    for i, lam in enumerate(ev):
        if lam.imag <= 1e-6:
            continue
        v = vec[:, i]
        s = abs(v[beta_index]) / np.linalg.norm(v[:5])
        if s > score:
            best, score = lam, s
    if best is None:
        raise ValueError("no oscillatory mode")
    return complex(best)


def log_decrement(t, y, skip_s: float = 0.0):
    """(zeta, wn) from successive extrema of an oscillation y(t).

    Uses peak-to-peak amplitudes of consecutive half cycles, h_k = |y_{k+1} - y_k| at the
    extrema, which decay as exp(-zeta wn T_d / 2) per half period; a slow drift
    (spiral, washout) affects them little. Needs at least 3 extrema after ``skip_s``.
    """
    t, y = np.asarray(t, float), np.asarray(y, float)
    keep = t >= skip_s
    t, y = t[keep], y[keep]
    dy = np.diff(y)
    idx = np.where(np.sign(dy[:-1]) * np.sign(dy[1:]) < 0)[0] + 1
    if len(idx) < 4:
        raise ValueError(f"only {len(idx)} extrema found; need a longer oscillation")
    te, ye = t[idx], y[idx]
    h = np.abs(np.diff(ye))
    ratios = h[:-1] / h[1:]
    delta_half = float(np.mean(np.log(ratios)))      # per half period
    half_period = float(np.mean(np.diff(te)))
    delta = 2.0 * delta_half
    zeta = delta / np.sqrt(4.0 * np.pi ** 2 + delta ** 2)
    wd = np.pi / half_period
    return zeta, wd / np.sqrt(1.0 - zeta ** 2)


def yaw_damper_loop(A, B, yd_abc, rudder_per_yd: float = RUDDER_PER_YD, rudder_col: int = 1,
                    r_index: int = 4):
    """Closed-loop matrix [aircraft; yaw damper] with rudder = rudder_per_yd * yd output.

    ``yd_abc`` = (Ay, By, Cy) of the linearized yaw damper (input yaw rate, output x_yd).
    """
    Ay, By, Cy = (np.atleast_2d(np.asarray(a, float)) for a in yd_abc)
    n, k = A.shape[0], Ay.shape[0]
    Acl = np.zeros((n + k, n + k))
    Acl[:n, :n] = A
    Acl[:n, n:] = rudder_per_yd * np.outer(B[:, rudder_col], Cy.reshape(-1))
    Acl[n:, n:] = Ay
    Acl[n:, r_index] = By.reshape(-1)
    return Acl


def closed_loop_dutch_roll(case_name: str, yaw_damper, rudder_per_yd: float = RUDDER_PER_YD):
    """(zeta, wn, eigenvalues) of the Dutch roll with the yaw damper (engaged channels) closed."""
    A, B, _, _ = dimensional_matrices(flight_case(case_name))
    Acl = yaw_damper_loop(A, B, linearize_yaw_damper(yaw_damper), rudder_per_yd)
    lam = dutch_roll_mode(Acl)
    z, w = zeta_wn(lam)
    return z, w, np.linalg.eigvals(Acl)


def gain_sweep(case_name: str, yaw_damper, gain_factors):
    """Root-locus data: for each factor, scale every channel's gain; returns list of dicts."""
    rows = []
    for f in gain_factors:
        chans = [dc.replace(c, gain_m_per_rad_s=c.gain_m_per_rad_s * f)
                 for c in yaw_damper.channels]
        yd = dc.replace(yaw_damper, channels=chans)
        z, w, ev = closed_loop_dutch_roll(case_name, yd)
        rows.append({"factor": float(f), "zeta": z, "wn": w, "eigenvalues": ev})
    return rows



def simulate_rudder_step(case_name: str, step_rad: float, t_final: float, yaw_damper=None,
                         dt_log: float = 0.01):
    """Aircraft (+ optional YawDamperBlock, ideal rudder actuator) after a pilot rudder step at
    t = 0.

    Rudder = step_rad + RUDDER_PER_YD * yd_command. Returns (t, y, yd): y the aircraft
    outputs (7 x N), yd the yaw-damper command (m, N; zeros without a yaw damper).
    """
    b = DiagramBuilder()
    ac = b.AddSystem(make_aircraft(case_name))
    mux = b.AddSystem(Multiplexer([1, 1, 1]))
    zero = b.AddSystem(ConstantVectorSource([0.0]))
    pilot = b.AddSystem(ConstantVectorSource([float(step_rad)]))
    b.Connect(zero.get_output_port(), mux.get_input_port(0))
    b.Connect(zero.get_output_port(), mux.get_input_port(2))
    b.Connect(mux.get_output_port(), ac.get_input_port())
    log = LogVectorOutput(ac.get_output_port(), b, dt_log)
    yd_log = None
    if yaw_damper is None:
        b.Connect(pilot.get_output_port(), mux.get_input_port(1))
    else:
        yd = b.AddSystem(YawDamperBlock(yaw_damper))
        demux = b.AddSystem(Demultiplexer(7, 1))
        b.Connect(ac.get_output_port(), demux.get_input_port())
        b.Connect(demux.get_output_port(4), yd.input("yaw_rate"))
        gain = b.AddSystem(Gain(RUDDER_PER_YD, 1))
        add = b.AddSystem(Adder(2, 1))
        b.Connect(yd.GetOutputPort("yd_command"), gain.get_input_port())
        b.Connect(gain.get_output_port(), add.get_input_port(0))
        b.Connect(pilot.get_output_port(), add.get_input_port(1))
        b.Connect(add.get_output_port(), mux.get_input_port(1))
        yd_log = LogVectorOutput(yd.GetOutputPort("yd_command"), b, dt_log)
    d = b.Build()
    sim = Simulator(d)
    sim.get_mutable_integrator().set_target_accuracy(1e-6)
    sim.AdvanceTo(t_final)
    ctx = sim.get_context()
    lg = log.FindLog(ctx)
    t, y = lg.sample_times(), lg.data()
    yd_data = yd_log.FindLog(ctx).data()[0] if yd_log is not None else np.zeros_like(t)
    return t, y, yd_data


def aircraft_state_slice(diagram, context):
    """Indices of the aircraft's 5 states [beta, phi, p, psi, r] in the diagram's state vector."""
    aircraft = diagram.GetSubsystemByName("aircraft")
    marker = diagram.CreateDefaultContext()
    xc = marker.get_mutable_continuous_state_vector()
    xc.SetFromVector(np.zeros(xc.size()))
    sub = aircraft.GetMyMutableContextFromRoot(marker)
    sub.SetContinuousState(np.arange(1.0, 6.0))
    full = marker.get_continuous_state_vector().CopyToVector()
    idx = [int(np.nonzero(full == k)[0][0]) for k in range(1, 6)]
    return idx


def dutch_roll_of(diagram, context, wn_range=(0.5, 6.0)):
    """(zeta, wn, eigenvalue, all eigenvalues) of the closed-loop Dutch roll at the context."""
    J = jacobian(diagram, context)
    lam, vec = np.linalg.eig(J)
    idx = aircraft_state_slice(diagram, context)
    r_i, beta_i = idx[4], idx[0]
    best, score = None, -1.0
    for k, lam_k in enumerate(lam):
        if lam_k.imag <= 0:
            continue
        z, w = zeta_wn(lam_k)
        if not (wn_range[0] <= w <= wn_range[1]):
            continue
        v = vec[:, k] / np.linalg.norm(vec[:, k])
        s = abs(v[r_i]) + abs(v[beta_i])
        if s > score:
            best, score = lam_k, s
    if best is None:
        raise ValueError("no oscillatory mode in the Dutch-roll frequency range")
    z, w = zeta_wn(best)
    return z, w, best, lam
