description: >
  Thesis sec. 5.3.2.2, Table 5.3 (S3): clearance off, friction on, a short constant-rate pedal
  sweep near neutral on the full model; a 2^3 full factorial on the static/dynamic ratios of
  F1 the added (connection) friction (pedal, summing mechanism, input link), F2 the cable
  friction, F3 the valve friction, 1.1 / 1.4. Objective: the rudder's peak kinetic energy
  (the thesis' in lbf*in, converted). The sweep rate is "the RMS rate of the Fig. 5.5 pedal
  motion after the initial motion", not given: assumed 0.25 in/s (0.5 in in 2 s from
  neutral), closed loop (ch5_kick_closed_loop with its pedal replaced by the sweep).
scenario: ch5_kick_closed_loop
set:
  - "rods.summing=!RigidConnection {}"
  - "rods.front=!RigidConnection {}"
  - "pilot=!PedalPositionProfile {times_s: [0.0, 0.5, 2.5], positions_m: [0.0, 0.0, 0.0127]}"
  - "simulation.duration_s=4.0"
design: {type: full_factorial}
factors:
  - name: added_ratio
    thesis_name: F1
    paths: [friction.pedal.mu_static, friction.summing.mu_static, friction.input_link.mu_static]
    levels: [1.1, 1.4]
  - name: cable_ratio
    thesis_name: F2
    paths: [friction.forward_cable.mu_static, friction.aft_cable.mu_static]
    levels: [1.1, 1.4]
  - name: valve_ratio
    thesis_name: F3
    paths: [actuator.friction.static_N]
    levels: [4.4038, 5.6047]     # 1.1 / 1.4 x the 0.9 lbf dynamic valve friction
    unit: N
responses:
  - {peak_kinetic_energy: {body: rudder}}
  - {peak_abs: {signal: rudder_rate_degps}}
objective: peak_kinetic_energy_rudder_J
thesis:
  source: "Table 5.3 (T:2990-3006), sec. 5.3.2.2"
  response: peak_kinetic_energy_rudder_J
  unit: lbf_in
  runs: [0.0155, 0.0162, 0.0168, 0.0169, 0.0159, 0.0158, 0.0169, 0.0171]
  main_effects: {cable_ratio: 0.00107, valve_ratio: 0.00023, added_ratio: 0.00008}
  findings:
    - "cable friction matters most, then the valve, the added friction least; every interaction below 0.0002 lbf*in: 'no cross-effect' (T:3004-3006)"
