description: >
  The fleet answer: the probability of a yaw kick over the fleet's tolerances, the inspection
  and acceptance limits that bring it under a target, verified by a fresh Monte Carlo, and
  Sobol indices with intervals. Each run is a 30 s flight in the closed loop
  (ch5_kick_closed_loop) against one shared twin without clearance and stiction. Every factor
  is drawn from the fleet (yaw_drake.doe.tolerances): a new part's distribution, its drift per
  inspection interval, and the limit at which an inspection replaces it. Values are SI; the
  comments give the manual's units. The tolerances are assumed independent.
base: monte_carlo
design: {type: latin_hypercube, samples: 1000, seed: 13}     # the survey
objective: kick_2s_step_deg
threshold: 0.0          # set from fleet.threshold when the study runs
fleet:
  response: kick_2s_step_deg          # the largest rudder change within 2 s: the kick proper
  two_sided: true
  threshold: {lateral_g: 0.01, rise_s: 2.0}    # sec. 1.2's "about 0.01 g", a 2 s rise (sec. 5.3)
  target_p: 0.01
  refine: {samples: 300, rounds: 2}
  verify: {samples: 1000, rounds: 2, pass_probability: 0.9}
  metamodel: pce
  sobol: {bootstrap: 100}
factors:
  # Rod-end clearances (per joint; the factor is the sum over the joints lumped on one rod).
  # New: the total diametric clearance 0.0002-0.0026 in of sec. 4.3.3.1. Wear: assumed, median
  # 0.0004 in per inspection interval, 5 % of rod ends three times that. Limit in force:
  # assumed 0.005 in per joint, about twice the new-part maximum (a usual rod-end criterion);
  # the tightest: 0.001 in (a selective fit of new parts below it).
  - name: input_clearance
    paths: [rods.front.clearance_m]
    unit: m
    fleet:
      new: {type: uniform, low: 5.08e-6, high: 6.604e-5}
      wear: {type: lognormal, median: 1.016e-5, p95: 3.048e-5}
      joints: 2
      limit: {side: upper, from: 1.27e-4, floor: 2.54e-5, unit: in}
      source: "new: sec. 4.3.3.1 (0.0002-0.0026 in per joint); input mechanism 2 joints (sec. 4.3.3.3); wear, limit: assumed"
  - name: summing_clearance
    paths: [rods.summing.clearance_m]
    unit: m
    fleet:
      new: {type: uniform, low: 5.08e-6, high: 6.604e-5}
      wear: {type: lognormal, median: 1.016e-5, p95: 3.048e-5}
      joints: 4
      limit: {side: upper, from: 1.27e-4, floor: 2.54e-5, unit: in}
      source: "new: sec. 4.3.3.1; summing mechanism 4 joints lumped (sec. 4.3.3.3); wear, limit: assumed"
  - name: pcu_input_clearance
    paths: [rods.input.clearance_m]
    unit: m
    fleet:
      new: {type: uniform, low: 5.08e-6, high: 6.604e-5}
      wear: {type: lognormal, median: 1.016e-5, p95: 3.048e-5}
      joints: 1
      limit: {side: upper, from: 1.27e-4, floor: 2.54e-5, unit: in}
      source: "new: sec. 4.3.3.1; the torque tube / PCU input rod, 1 joint; wear, limit: assumed"
  # Static/dynamic friction ratios. New: 1.1-1.5, the range chapter 5 varies (sec. 5.3.2).
  # Drift: assumed, lubricant ageing and contamination raise the breakout, median 0.02 per
  # interval, 5 % of bearings 0.08. Limit: assumed, a bearing cleaned and relubricated (as new)
  # above a ratio of 2.0; the tightest 1.2.
  - &ratio
    name: forward_cable_ratio
    paths: [friction.forward_cable.mu_static]
    fleet: &ratio_fleet
      new: {type: uniform, low: 1.1, high: 1.5}
      wear: {type: lognormal, median: 0.02, p95: 0.08}
      limit: {side: upper, from: 2.0, floor: 1.2}
      source: "new: sec. 5.3.2's range of the static/dynamic ratio; drift, limit: assumed"
  - {<<: *ratio, name: aft_cable_ratio, paths: [friction.aft_cable.mu_static]}
  - {<<: *ratio, name: pedal_ratio, paths: [friction.pedal.mu_static]}
  - {<<: *ratio, name: summing_ratio, paths: [friction.summing.mu_static]}
  - {<<: *ratio, name: input_link_ratio, paths: [friction.input_link.mu_static]}
  # The control valve's static friction: 1.1-1.5 x the 0.9 lbf Coulomb friction "in the PCU
  # code" (sec. 4.3.2; the ratio range of sec. 5.3.2). No drift assumed; the limit is the PCU
  # acceptance test's breakout force: in force the new maximum 1.35 lbf, the tightest 1.03 lbf.
  - name: valve_static
    paths: [actuator.friction.static_N]
    unit: N
    fleet:
      new: {type: uniform, low: 4.4038, high: 6.0052}
      limit: {side: upper, from: 6.0052, floor: 4.6, unit: lbf}
      source: "new: sec. 4.3.2 (0.9 lbf) x sec. 5.3.2's ratio range; acceptance limit: assumed"
  # Part properties no inspection sees (their spread only). The friction law's transition
  # velocity and pre-sliding are held by chapter 5 at the values sec. 5.3.2.1 chose; here they
  # vary over the fleet about those values (the monte_carlo study spans Table 5.2's whole test
  # range instead, which is what the law could be, not how aircraft differ).
  - name: transition_velocity
    paths: [friction.forward_cable.transition_velocity, friction.aft_cable.transition_velocity,
            friction.pedal.transition_velocity, friction.summing.transition_velocity,
            friction.input_link.transition_velocity, actuator.friction.transition_velocity_m_per_s]
    unit: m/s
    fleet:
      new: {type: lognormal, median: 1.016e-2, p95: 2.032e-2}
      source: "sec. 5.3.2.1 fixes 0.4 in/s for chapter 5; its spread over the fleet assumed: a factor 2 at 95 % (lubricant and temperature). Table 5.2's 4e-4..0.4 in/s is a test range of the friction law, not a fleet's spread"
  - name: pre_sliding
    paths: [friction.forward_cable.max_stiction_deformation, friction.aft_cable.max_stiction_deformation,
            friction.pedal.max_stiction_deformation, friction.summing.max_stiction_deformation,
            friction.input_link.max_stiction_deformation, actuator.friction.max_stiction_deformation_m]
    unit: m
    fleet:
      new: {type: uniform, low: 2.54e-6, high: 5.08e-6}
      source: "sec. 5.3.2.1 fixes 0.0002 in (5.08 um) for chapter 5; assumed: the fleet's parts between half of it and it"
  - name: cable_installation_factor
    paths: [cables.installation_factor]
    fleet:
      new: {type: uniform, low: 1.0, high: 1.3}
      source: "assumed: sec. 4.2's installation factor I_f, 1.0-1.3"
  # Cable pretension: rigged to 100 lbf with a 2.5 lbf scatter (assumed: a +-10 lbf rigging
  # tolerance at 4 sd); loses a median 1 lbf per interval (stretch, temperature; assumed);
  # re-rigged below 90 lbf today (the 90-110 lbf band, assumed); the tightest 97 lbf.
  - name: cable_pretension
    paths: [cables.pretension_N]
    unit: N
    fleet:
      new: {type: normal, mean: 444.82, sd: 11.12}
      wear: {type: lognormal, median: 4.448, p95: 13.34}
      limit: {side: lower, from: 400.34, floor: 431.5, unit: lbf}
      source: "assumed: 100 lbf rigging, 90 lbf re-rig limit; loss per interval assumed"
  - name: feel_damping
    paths: [feel.damping_N_s_per_m]
    unit: N*s/m
    fleet:
      new: {type: uniform, low: 110.0, high: 330.0}
      source: "assumed: +-50 % of the feel unit's 220 N*s/m"
