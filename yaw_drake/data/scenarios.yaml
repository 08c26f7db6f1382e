# Named scenarios. Each is a partial Scenario (yaw_drake/config.py); what is not said keeps the
# defaults there. Units SI (pedal displacement at the 16 in pedal arm, m).

default:
  description: pedals at rest, nominal linkage, ideal servo
  simulation: {duration_s: 2.0}

static_sweep:
  description: >
    Slow full pedal position sweep (thesis 4.4.5, 60 s): 0 -> +3.3 in -> -3.3 in -> 0,
    ground, no aerodynamic load. Measures pedal force vs position and rudder vs pedal.
  pilot: !PedalPositionProfile
    times_s: [0.0, 15.0, 45.0, 60.0]
    positions_m: [0.0, 0.08382, -0.08382, 0.0]
  simulation: {duration_s: 60.0}

rate_sweep:
  description: constant-rate pedal sweep 0 -> +2 in in 4 s, then hold (thesis 4.2.4.1)
  pilot: !PedalPositionProfile
    times_s: [0.0, 4.0]
    positions_m: [0.0, 0.0508]
  simulation: {duration_s: 6.0}

pedal_release_one_third:
  description: >
    Pedal release test (thesis 4.4.6): pedal pushed to 1/3 of full travel (1.2 in) in 0.5 s,
    held, force released at 1.5 s.
  pilot: !PedalPositionProfile
    times_s: [0.0, 0.5]
    positions_m: [0.0, 0.03048]
    release_time_s: 1.5
  simulation: {duration_s: 3.0}

pedal_release_two_thirds:
  description: pedal release test at 2/3 of full travel (2.4 in)
  pilot: !PedalPositionProfile
    times_s: [0.0, 0.5]
    positions_m: [0.0, 0.06096]
    release_time_s: 1.5
  simulation: {duration_s: 3.0}

pedal_kick:
  description: a medium pedal force kick (60 N for 1 s), then feet off
  pilot: !PedalForceProfile
    times_s: [0.0, 0.2, 1.2, 1.4]
    forces_N: [0.0, 60.0, 60.0, 0.0]
  simulation: {duration_s: 4.0}
