description: >
  A small study for `make run` and for trying the machinery: the closed-loop kick_and_rest to
  4 s (the pedal kick over the first 2 s, then rest), a 2^2 full factorial on the summing and
  input clearances (4 and 2 joints of 0.0002 / 0.0026 in lumped, as thesis Table 5.4), against
  the twin with rigid rods and no stiction (static = dynamic friction), computed once.
scenario: kick_and_rest
set: ["simulation.duration_s=4.0"]
reference:
  set:
    - "rods.front=!RigidConnection {}"
    - "rods.summing=!RigidConnection {}"
    - "rods.input=!RigidConnection {}"
    - "friction.forward_cable.mu_static=1.0"
    - "friction.aft_cable.mu_static=1.0"
    - "friction.pedal.mu_static=1.0"
    - "friction.summing.mu_static=1.0"
    - "friction.input_link.mu_static=1.0"
design: {type: full_factorial}
factors:
  - name: summing_clearance
    paths: [rods.summing.clearance_m]
    levels: [2.032e-5, 2.6416e-4]     # 0.0008 / 0.0104 in (4 x 0.0002 / 4 x 0.0026 in)
    unit: m
  - name: input_clearance
    paths: [rods.input.clearance_m]
    levels: [1.016e-5, 1.3208e-4]     # 0.0004 / 0.0052 in (2 joints)
    unit: m
responses:
  - {max_abs_difference: {signal: rudder_deg, after_s: 2.0}}
  - {peak_abs: {signal: rudder_deg}}
  - {rest_change: {signal: rudder_deg, at_s: 2.0}}
  - {peak_feel_energy: {after_s: 2.0}}
objective: max_abs_difference_rudder_deg
