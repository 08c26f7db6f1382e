description: >
  A production line's aircraft: 1,000 configurations of every tolerance at once, Latin
  hypercube over the ranges of the issue, each a 30 s flight in the closed loop
  (ch5_kick_closed_loop to 30 s) against one shared twin without clearance and stiction.
  Clearances 0.0002-0.0026 in per joint (lumped: summing mechanism 4 joints, input mechanism
  2 on rods.front, the torque tube / PCU input rod 1); static/dynamic ratios 1.1-1.5 at each
  friction location and the valve (its static force over the 0.9 lbf dynamic); the stiction
  transition velocity (1.016e-5..1.016e-2 m/s local to each joint, log: Table 5.2's 4e-4 /
  0.4 in/s) and pre-sliding (1-5.08 um local, Table 5.2's levels) at every location and the
  valve; the cable installation factor (assumed 1.0-1.3) and
  pretension (assumed rigging tolerance 90-110 lbf); the feel-unit damping (assumed +-50 % of
  its 220 N*s/m). Threshold for the tolerance band: 0.10 deg (assumed: the low end of Table
  5.4's range).
scenario: ch5_kick_closed_loop
set: ["simulation.duration_s=30.0", "rods.input=!RodEndClearance {}"]
reference:
  protocol: kick     # one closed-loop twin without clearance and stiction (Coulomb kept), shared;
                     # per_run: true gives each run its own (exact for the cable and feel factors,
                     # which the shared twin holds at nominal; twice the runs)
design: {type: latin_hypercube, samples: 1000, seed: 13}
factors:
  - {name: input_clearance, paths: [rods.front.clearance_m], range: [1.016e-5, 1.3208e-4], unit: m}
  - {name: summing_clearance, paths: [rods.summing.clearance_m], range: [2.032e-5, 2.6416e-4], unit: m}
  - {name: pcu_input_clearance, paths: [rods.input.clearance_m], range: [5.08e-6, 6.604e-5], unit: m}
  - {name: forward_cable_ratio, paths: [friction.forward_cable.mu_static], range: [1.1, 1.5]}
  - {name: aft_cable_ratio, paths: [friction.aft_cable.mu_static], range: [1.1, 1.5]}
  - {name: pedal_ratio, paths: [friction.pedal.mu_static], range: [1.1, 1.5]}
  - {name: summing_ratio, paths: [friction.summing.mu_static], range: [1.1, 1.5]}
  - {name: input_link_ratio, paths: [friction.input_link.mu_static], range: [1.1, 1.5]}
  - {name: valve_static, paths: [actuator.friction.static_N], range: [4.4038, 6.0052], unit: N}
  - name: transition_velocity
    paths: [friction.forward_cable.transition_velocity, friction.aft_cable.transition_velocity,
            friction.pedal.transition_velocity, friction.summing.transition_velocity,
            friction.input_link.transition_velocity, actuator.friction.transition_velocity_m_per_s]
    range: [1.016e-5, 1.016e-2]
    scale: log
    unit: m/s
  - name: pre_sliding
    paths: [friction.forward_cable.max_stiction_deformation, friction.aft_cable.max_stiction_deformation,
            friction.pedal.max_stiction_deformation, friction.summing.max_stiction_deformation,
            friction.input_link.max_stiction_deformation, actuator.friction.max_stiction_deformation_m]
    range: [1.0e-6, 5.08e-6]
    unit: m
  - {name: cable_installation_factor, paths: [cables.installation_factor], range: [1.0, 1.3]}
  - {name: cable_pretension, paths: [cables.pretension_N], range: [400.3, 489.3], unit: N}
  - {name: feel_damping, paths: [feel.damping_N_s_per_m], range: [110.0, 330.0], unit: N*s/m}
responses:
  - kick
objective: kick_objective_deg
threshold: 0.10
