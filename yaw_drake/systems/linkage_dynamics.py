"""The MultibodyPlant's own equations of motion as a Block, for the fused closed loop.

``LinkageDynamics`` takes the continuous-time linkage ``MultibodyPlant`` (loaded from
``sdf/linkage.sdf``) and a context holding its parameters (inertia overrides applied),
converts the plant to ``pydrake.symbolic`` (``plant.ToSymbolic()``) and asks it for its time
derivatives with symbolic positions, velocities and applied generalized forces: the plant's
articulated-body forward dynamics, gravity, joint damping and bias terms, exactly as the plant
computes them, as expressions. Fused with the force Blocks, the closed loop becomes one C++
system with no MultibodyPlant evaluation and no port traffic between them.

Its states are the plant's ``[q; v]`` in scaled units, ``x = [q / q_scale; v / v_scale]``
(``StateScales``): Drake's error-controlled integrators weigh every state's error as an
absolute number against the accuracy (``IntegratorBase::CalcStateChangeNorm``, weights 1; the
Python API exposes no weights), so the scale *is* the error weight: a state is resolved to
``accuracy * scale`` in its own unit.

Ports: input ``generalized_force`` (nv, N or N*m per joint, as the plant's
applied-generalized-force port); output ``linkage_state`` ([q; v], SI, the plant's state
output, state only). ``tests/systems/test_linkage_dynamics.py`` checks the derivatives against the
plant's ``EvalTimeDerivatives`` and a fused closed-loop run against the one with the plant.
"""
import dataclasses as dc
import typing

import numpy as np
import pydrake.symbolic as sym

from ..engine import mathfn as m
from ..engine.blocks import Block
from ..errors import InputError


@dc.dataclass
class StateScales:
    """Units the integrator measures the linkage state in (its error weights, inverted).

    Per joint of ``linkage.JOINTS``: position unit (rad, or m on the piston slide) and
    velocity unit (rad/s, m/s). Missing joints: 1 (Drake's default weight).
    """
    position: typing.Dict[str, float] = dc.field(default_factory=dict)
    velocity: typing.Dict[str, float] = dc.field(default_factory=dict)

    def check(self, path, joints):
        """``joints``: the plant's joint names (``linkage.JOINTS``)."""
        for kind in ("position", "velocity"):
            for j, s in getattr(self, kind).items():
                if j not in joints:
                    raise InputError(f"{path}.{kind}.{j}", f"no joint '{j}' (joints: "
                                     f"{', '.join(joints)})")
                if not s > 0:
                    raise InputError(f"{path}.{kind}.{j}", f"must be > 0, got {s}")


def symbolic_forward_dynamics(plant, plant_context):
    """The plant's xdot = f(q, v, tau) as expressions.

    Returns (q_vars, v_vars, tau_vars, xdot) with xdot an object array (nq + nv).
    ``plant_context`` supplies the parameters (masses, inertias, gravity is the plant's).
    """
    ps = plant.ToSymbolic()
    ctx = ps.CreateDefaultContext()
    ctx.SetTimeStateAndParametersFrom(plant_context)
    nq, nv = plant.num_positions(), plant.num_velocities()
    q = np.array([sym.Variable(f"q{i}") for i in range(nq)])
    v = np.array([sym.Variable(f"v{i}") for i in range(nv)])
    tau = np.array([sym.Variable(f"tau{i}") for i in range(nv)])
    ps.SetPositions(ctx, q)
    ps.SetVelocities(ctx, v)
    ps.get_applied_generalized_force_input_port().FixValue(ctx, tau)
    xdot = ps.EvalTimeDerivatives(ctx).CopyToVector()
    return q, v, tau, xdot


class LinkageDynamics(Block):
    """The linkage plant's forward dynamics in scaled state units (see the module doc)."""

    def __init__(self, plant, plant_context, joint_index, scales: StateScales = None):
        scales = scales or StateScales()
        ji = joint_index
        self.nq, self.nv = ji.nq, ji.nv
        sq, sv = np.ones(self.nq), np.ones(self.nv)
        for j, s in scales.position.items():
            sq[ji.q[j]] = s
        for j, s in scales.velocity.items():
            sv[ji.v[j]] = s
        self.scale = np.concatenate([sq, sv])
        self._q, self._v, self._tau, self._xdot = symbolic_forward_dynamics(plant, plant_context)
        x0 = plant_context.get_continuous_state_vector().CopyToVector() / self.scale
        names = list(plant.GetStateNames(False))     # e.g. rudder_hinge_q, rudder_hinge_w
        super().__init__(inputs={"generalized_force": self.nv},
                         outputs={"linkage_state": (self.nq + self.nv, False)},
                         num_states=self.nq + self.nv, initial_state=x0, state_names=names)

    def _unscaled(self, x):
        return [x[i] * self.scale[i] for i in range(self.nq + self.nv)]

    def derivatives(self, t, x, u):
        s = self._unscaled(x)
        tau = u["generalized_force"]
        values = list(zip(self._q, s[:self.nq])) + list(zip(self._v, s[self.nq:])) + \
            list(zip(self._tau, [tau[i] for i in range(self.nv)]))
        symbolic = any(isinstance(val, (sym.Expression, sym.Variable)) for _, val in values)
        if symbolic:
            sub = {var: (val if isinstance(val, sym.Expression) else sym.Expression(val))
                   for var, val in values}
            xdot = [e.Substitute(sub) for e in self._xdot]
        else:
            env = {var: float(val) for var, val in values}
            xdot = [e.Evaluate(env) for e in self._xdot]
        return m.vector(*[xdot[i] / self.scale[i] for i in range(self.nq + self.nv)])

    def output(self, name, t, x, u):
        return m.vector(*self._unscaled(x))
