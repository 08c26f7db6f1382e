"""Yaw damper (thesis sec. 2.1.3.5, 3.2.2.6): rate gyro -> washout -> gain -> limited actuator.

Each channel, with r the aircraft yaw rate (rad/s):
    gyro          g' = (r - g) / tau_g                       (first-order rate gyro)
    washout       w' = (g - w) / tau_w,   r_hp = g - w       (high pass tau_w s / (tau_w s + 1))
    command       c  = e(t) * A tanh(K r_hp / A)            (authority A, smooth)
    actuator      x' = R tanh((c - x) / (R tau_a))           (rate limit R, time constant tau_a)
x is the channel's yaw-damper actuator displacement (m). The engage factor e(t) rises
from 0 to 1 over ``engage_ramp_s`` from ``engage_time_s`` (ADAMS STEP); a disabled
channel has e = 0. Two channels act in parallel on the yaw-damper/trim mixer:
``yd_command`` = x_1 + x_2 (m), a state-only output (no feedthrough, no algebraic loop).
The integrator multiplies it by ratio4 = 0.532855 m/m (App. E) into the PCU command.

Sign: positive rudder (trailing edge left) yaws the nose left (C_n_dr < 0), so a
positive gain K (rudder = +k r) opposes the yaw rate and damps the Dutch roll.

Design (values below; measured with ``yaw_drake.studies.dutch_roll.closed_loop_dutch_roll``,
ideal rudder actuator, rudder = ratio4 / 0.10437 * x_yd = 5.105 rad/m * x_yd):
the Dutch roll is at 1.76 rad/s (cruise) and 2.1 rad/s (yaw-kick case). A washout
time constant of 2.5 s puts the corner at 0.4 rad/s: at the Dutch roll the filter
passes 97.5 % of the yaw rate with 13 deg of phase lead, so the damper acts almost as
pure rate feedback, while a steady turn or a sustained pedal input is washed out
(the damper's contribution falls to 5 % within 3 tau_w = 7.5 s). A washout cannot
separate the pilot's whole 4 rad/s bandwidth from the 1.76 rad/s Dutch roll, which lies
inside it; what it guarantees is that the pilot's sustained (quasi-steady) inputs,
the ones that set a heading change or a sideslip, are not opposed. A shorter tau_w
(1 s) would cost damping (phase lead 30 deg, gain 0.87 at 1.76 rad/s); a longer one
(> 4 s) fights steady turns for longer.
"""

import dataclasses as dc
import typing

import numpy as np

from ..engine import mathfn as m
from ..engine.blocks import Block
from ..errors import require, require_positive


@dc.dataclass
class YawDamperChannel:
    """One yaw-damper channel (the supplier's law is unknown, sec. 1.2: values are
    designed/assumed)."""
    gyro_time_constant_s: float = 0.02      # assumed: rate gyro bandwidth ~50 rad/s
    washout_time_constant_s: float = 2.5    # designed: see module docstring
    gain_m_per_rad_s: float = 0.045         # designed: m of YD actuator per rad/s of yaw rate
                                            # (two channels give rudder/r = 2 * 5.105 * 0.045
                                            # = 0.46 rad per rad/s)
    authority_m: float = 0.00855            # assumed: +-2.5 deg of rudder per channel
                                            # (0.0436 rad / 5.105 rad/m)
    rate_limit_m_per_s: float = 0.0684      # assumed: 20 deg/s of rudder per channel
    actuator_time_constant_s: float = 0.05  # assumed: YD servo bandwidth 20 rad/s
    enabled: bool = True                    # channel switch
    engage_time_s: float = 0.0              # engage at this time (<= 0: engaged from the start)
    engage_ramp_s: float = 0.1              # assumed: smooth engagement (ADAMS STEP) over this time

    def check(self, path):
        require_positive(self, path, "gyro_time_constant_s", "washout_time_constant_s",
                         "authority_m", "rate_limit_m_per_s", "actuator_time_constant_s",
                         "engage_ramp_s")
        require(self.gain_m_per_rad_s >= 0, f"{path}.gain_m_per_rad_s",
                f"must be >= 0 (a negative gain drives the Dutch roll), "
                f"got {self.gain_m_per_rad_s}")


@dc.dataclass
class YawDamper:
    """Two yaw dampers in parallel (sec. 3.2.2.6), each switchable, plus a master switch."""
    enabled: bool = True
    channels: typing.List[YawDamperChannel] = dc.field(
        default_factory=lambda: [YawDamperChannel(), YawDamperChannel()])

    def check(self, path):
        require(len(self.channels) >= 1, f"{path}.channels", "needs at least one channel")
        for i, c in enumerate(self.channels):
            c.check(f"{path}.channels[{i}]")


@dc.dataclass
class NoYawDamper:
    """Null variant: same ports and states, output always zero."""

    def check(self, path):
        pass


YawDamperParams = typing.Union[YawDamper, NoYawDamper]


def _active_channels(params):
    """(channel, engaged) pairs; NoYawDamper behaves as two disabled default channels."""
    if isinstance(params, NoYawDamper):
        return [(YawDamperChannel(), False), (YawDamperChannel(), False)]
    return [(c, bool(params.enabled and c.enabled)) for c in params.channels]


def engage_factor(c: YawDamperChannel, engaged: bool, t):
    if not engaged:
        return 0.0
    if c.engage_time_s <= 0:
        return 1.0
    return m.step(t, c.engage_time_s, 0.0, c.engage_time_s + c.engage_ramp_s, 1.0)


def channel_derivatives(c: YawDamperChannel, engaged: bool, t, r, g, w, x):
    """(g', w', x') of one channel (module docstring)."""
    dg = (r - g) / c.gyro_time_constant_s
    dw = (g - w) / c.washout_time_constant_s
    a = c.authority_m
    cmd = engage_factor(c, engaged, t) * a * m.tanh(c.gain_m_per_rad_s * (g - w) / a)
    rl = c.rate_limit_m_per_s
    dx = rl * m.tanh((cmd - x) / (rl * c.actuator_time_constant_s))
    return dg, dw, dx


class YawDamperBlock(Block):
    """Yaw damper channels in parallel.

    Input ``yaw_rate``: [r (rad/s)]. Output ``yd_command``: [x_yd (m)], sum of the
    channels' actuator displacements; state only. States per channel: gyro (rad/s),
    washout (rad/s), actuator (m).
    """

    def __init__(self, params: YawDamperParams):
        params.check("yaw_damper")
        self.params = params
        self.chans = _active_channels(params)
        names = [f"yd{i + 1}_{s}" for i in range(len(self.chans)) for s in ("gyro", "washout", "x")]
        super().__init__(inputs={"yaw_rate": 1}, outputs={"yd_command": (1, False),
                                                          "yd_command_rate": (1, False)},
                         num_states=3 * len(self.chans), state_names=names)

    def derivatives(self, t, x, u):
        r = u["yaw_rate"][0]
        out = []
        for i, (c, on) in enumerate(self.chans):
            out.extend(channel_derivatives(c, on, t, r, x[3 * i], x[3 * i + 1], x[3 * i + 2]))
        return m.vector(*out)

    def output(self, name, t, x, u):
        if name == "yd_command_rate":   # actuator rates depend on the channel states only
            total = 0.0
            for i, (c, on) in enumerate(self.chans):
                total = total + channel_derivatives(c, on, t, 0.0, x[3 * i], x[3 * i + 1],
                                                    x[3 * i + 2])[2]
            return m.vector(total)
        total = x[2]
        for i in range(1, len(self.chans)):
            total = total + x[3 * i + 2]
        return m.vector(total)


def linearize_yaw_damper(params: YawDamperParams, engaged_override: typing.Optional[bool] = None):
    """Small-signal (Ay, By, Cy) of the engaged yaw damper
    (limits unsaturated, t after engagement)."""
    blocks = []
    for c, on in _active_channels(params):
        on = on if engaged_override is None else engaged_override
        k = c.gain_m_per_rad_s if on else 0.0
        tg, tw, ta = c.gyro_time_constant_s, c.washout_time_constant_s, c.actuator_time_constant_s
        Ac = np.array([[-1 / tg, 0, 0], [1 / tw, -1 / tw, 0], [k / ta, -k / ta, -1 / ta]])
        blocks.append((Ac, np.array([1 / tg, 0, 0]), np.array([0, 0, 1.0])))
    n = 3 * len(blocks)
    Ay, By, Cy = np.zeros((n, n)), np.zeros(n), np.zeros(n)
    for i, (Ac, Bc, Cc) in enumerate(blocks):
        Ay[3 * i:3 * i + 3, 3 * i:3 * i + 3] = Ac
        By[3 * i:3 * i + 3] = Bc
        Cy[3 * i:3 * i + 3] = Cc
    return Ay, By, Cy
