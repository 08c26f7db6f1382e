description: >
  Thesis sec. 5.3.3, Table 5.4 (S4), as the thesis ran it: the two-step replay (step 1 flies
  the aircraft with the yaw damper and a linkage without the nonlinearities; step 2 drives the
  linkage alone with the recorded pedal, yaw-damper command and accelerations, nothing fed
  back; ch5_kick, issue 11). A 2^4 full factorial on the cable and valve static/dynamic friction ratios and the
  lumped summing-mechanism and input-mechanism clearances; objective: max |rudder with the
  nonlinearities - rudder without| after the initial pedal motion (T:2866-2868, the scenario's
  kick.after_s), against the twin with clearance and stiction off (Coulomb kept), computed once
  per study with step 1 and its recording and shared: every run is step 2 of its own linkage
  driven by that one recording, so all runs and the twin see the same aircraft and yaw-damper
  inputs. Run order = Table 5.4's trials (F1 slowest, F4 fastest).
scenario: ch5_kick
reference:
  protocol: kick     # the twin (studies.kick.without_twin), step 1 and its recording, shared
design: {type: full_factorial}
factors:
  - name: cable_ratio
    thesis_name: F1
    description: static/dynamic friction ratio of the cable runs (both quadrants)
    paths: [friction.forward_cable.mu_static, friction.aft_cable.mu_static]
    levels: [1.05, 1.4]
  - name: valve_ratio
    thesis_name: F2
    description: static/dynamic friction ratio of the PCU control valve (valve stiction)
    paths: [actuator.friction.static_N]
    levels: [4.2036, 5.6047]     # 1.05 / 1.4 x the 0.9 lbf (4.0034 N) dynamic valve friction
    unit: N
  - name: summing_clearance
    thesis_name: F3
    description: summing-mechanism clearance, 4 joints lumped (0.0008 / 0.0104 in)
    paths: [rods.summing.clearance_m]
    levels: [2.032e-5, 2.6416e-4]
    unit: m
  - name: input_clearance
    thesis_name: F4
    description: input-mechanism clearance, 2 joints lumped (0.0004 / 0.0052 in), pedals to the forward quadrant (issue 11's placement)
    paths: [rods.front.clearance_m]
    levels: [1.016e-5, 1.3208e-4]
    unit: m
responses:
  - kick                     # after the scenario's kick.after_s (4 s: the pedal motion ends at 3.8 s)
objective: kick_objective_deg
thesis:
  source: "Table 5.4 (T:3060-3090), sec. 5.3.3"
  response: kick_objective_deg
  unit: deg
  runs: [0.10311, 0.13154, 0.11613, 0.14068, 0.095711, 0.12419, 0.11804, 0.14111,
         0.10622, 0.12987, 0.11587, 0.14121, 0.10634, 0.1276, 0.12349, 0.14079]
  main_effects: {input_clearance: 0.0240, summing_clearance: 0.0141, cable_ratio: 0.0026,
                 valve_ratio: -0.0009}
  interactions: {"valve_ratio:summing_clearance": 0.0033}
  findings:
    - "mean 0.1226, range 0.0957-0.1412 deg; input clearance then summing clearance dominant"
    - "a kick of about 0.14 deg on a two second period about 10 s after the start, in every configuration (Fig. 5.13)"
    - "trial 16 rises in about 2 s and settles at 0.125 deg: a step-like change of the rest angle (T:3100-3102)"
    - "both clearances at minimum cut it by about 35 % (T:3157-3160)"
    - "the primary feel unit's potential energy is the main contribution, cable stretch a small one (Figs. 5.14-5.15)"
    - "the text says the kick 'primarily depends on valve stiction' (T:3157), which the table does not support"
