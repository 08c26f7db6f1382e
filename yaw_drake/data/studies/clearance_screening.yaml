description: >
  Thesis sec. 5.3.1 (S1, Figs. 5.8-5.10): friction off, a 2^3 full factorial on three of the
  four clearance locations (summing mechanism, the unnamed second location, the input
  mechanism) in the two-step replay. The levels are illegible in the thesis; taken as Table
  5.4's: n x 0.0002 / n x 0.0026 in with n joints lumped (summing 4, input 2, the unnamed
  location 1, assumed). Objective and twin (clearances rigid) as combined_open_loop.
scenario: ch5_kick
set:
  - "friction.forward_cable=!NullFriction {}"
  - "friction.aft_cable=!NullFriction {}"
  - "friction.pedal=!NullFriction {}"
  - "friction.summing=!NullFriction {}"
  - "friction.input_link=!NullFriction {}"
  - "actuator.friction=!NoValveFriction {}"
  - "rods.input=!RodEndClearance {}"
reference:
  protocol: kick
design: {type: full_factorial}
factors:
  - name: summing_clearance
    paths: [rods.summing.clearance_m]
    levels: [2.032e-5, 2.6416e-4]
    unit: m
  - name: unnamed_clearance
    description: the thesis' unnamed second location (Fig. 4.24 illegible); here the torque tube / PCU input rod, the one place left
    paths: [rods.input.clearance_m]
    levels: [5.08e-6, 6.604e-5]
    unit: m
  - name: input_clearance
    paths: [rods.front.clearance_m]
    levels: [1.016e-5, 1.3208e-4]
    unit: m
responses:
  - kick
objective: kick_objective_deg
thesis:
  source: "sec. 5.3.1, Figs. 5.8-5.10 (T:2880-2900)"
  findings:
    - "no kick, only a constant offset after the pedal motion (T:2885-2887)"
    - "the objective peaks at maximum clearance"
    - "the unnamed factor matters least and is fixed at its maximum afterwards (T:2899-2900)"
    - "the objective falls monotonically with the sum of the clearances (Fig. 5.10)"
