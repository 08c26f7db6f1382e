# Named scenarios. Each is a partial Scenario (yaw_drake/model/config.py); what is not said keeps the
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
    Pedal release test (thesis 4.4.6) on the validated ground model (nominal friction, hydraulic
    PCUs as the thesis' tripled force): pedal pushed to 1/3 of full travel (1.2 in) in 0.5 s,
    held, force released at 1.5 s.
  base: nominal_friction
  actuator: !HydraulicPcu {}
  pilot: !PedalPositionProfile
    times_s: [0.0, 0.5]
    positions_m: [0.0, 0.03048]
    release_time_s: 1.5
  simulation: {duration_s: 3.0}

pedal_release_two_thirds:
  description: pedal release test at 2/3 of full travel (2.4 in), as pedal_release_one_third
  base: pedal_release_one_third
  pilot: !PedalPositionProfile
    times_s: [0.0, 0.5]
    positions_m: [0.0, 0.06096]
    release_time_s: 1.5

pedal_kick:
  description: a medium pedal force kick (60 N for 1 s), then feet off
  pilot: !PedalForceProfile
    times_s: [0.0, 0.2, 1.2, 1.4]
    forces_N: [0.0, 60.0, 60.0, 0.0]
  simulation: {duration_s: 4.0}

nominal_friction:
  description: >
    The friction of Fig. 4.11 distributed at its locations, referred to the pedal (assumed
    split of a total of about 3.8 lbf dynamic, below the 5 lbf of sec. 4.2.5.6; static/dynamic
    1.2, inside the 1.1-1.5 of ch. 5; pre-sliding 5 um, transition velocity 1 mm/s of pedal
    travel, inside ch. 5's 1e-5..1e-2 m/s). Stiction damping: critical for the bristle
    stiffness (static force / pre-sliding) on the body it holds, referred to the pedal
    (friction.critical_stiction_damping): forward quadrant 4.9 kg, aft quadrant 1.37 kg,
    pedal 12 kg, torque tube 1.37 kg, input link 0.41 kg; more would add fast overdamped
    poles (-c/m) that only cost integrator steps. A base for the scenarios that want it.
  friction:
    forward_cable: !AdamsFriction {mu_static: 1.2, mu_dynamic: 1.0, preload: 6.67, transition_velocity: 1.0e-3, max_stiction_deformation: 5.0e-6, stiction_damping: 5600}
    aft_cable: !AdamsFriction {mu_static: 1.2, mu_dynamic: 1.0, preload: 4.45, transition_velocity: 1.0e-3, max_stiction_deformation: 5.0e-6, stiction_damping: 2400}
    pedal: !AdamsFriction {mu_static: 1.2, mu_dynamic: 1.0, preload: 2.22, transition_velocity: 1.0e-3, max_stiction_deformation: 5.0e-6, stiction_damping: 5000}
    summing: !AdamsFriction {mu_static: 1.2, mu_dynamic: 1.0, preload: 2.22, transition_velocity: 1.0e-3, max_stiction_deformation: 5.0e-6, stiction_damping: 1700}
    input_link: !AdamsFriction {mu_static: 1.2, mu_dynamic: 1.0, preload: 1.33, transition_velocity: 1.0e-3, max_stiction_deformation: 5.0e-6, stiction_damping: 720}

static_sweep_friction:
  description: the 60 s static sweep (thesis 4.4.5) with the nominal friction
  base: [static_sweep, nominal_friction]

kick_and_rest:
  description: >
    A yaw-kick-like closed loop (the bench case; the thesis' ch. 5 conditions are the ch5_*
    scenarios): 275 kt at 15,000 ft (yaw_kick case), a medium pedal FORCE kick over the first
    2 s, then feet off and a rest to 60 s with light Von Karman turbulence (0.5 m/s) and both
    yaw dampers on. Holds: hydraulic PCU (lumped, Coulomb valve friction without stick state),
    ADAMS-form friction at the Fig. 4.11 locations referred to the pedal (nominal_friction),
    rod-end clearance of 0.0026 in on the front, summing and torque-tube/PCU-input rods,
    cables, feel, hinge moment with its sideslip term. Not on: aircraft accelerations on the
    linkage (no gravity), valve stiction.
  base: nominal_friction
  flight_case: yaw_kick
  pilot: !PedalForceProfile
    times_s: [0.0, 0.3, 1.5, 2.0]
    forces_N: [0.0, 50.0, 50.0, 0.0]
  actuator: !HydraulicPcu {}
  hinge_moment: !LinearHingeMoment {}
  yaw_damper: !YawDamper {}
  turbulence: !VonKarmanLateral {sigma_m_per_s: 0.5, seed: 1, sample_period_s: 0.05}
  # 20 Hz white noise into the shaping filter: Nyquist 63 rad/s, far above the 2.2 rad/s Dutch
  # roll and the 0.23 rad/s gust corner (V/L); each sample is an event the integrator stops at
  rods:
    front: !RodEndClearance {clearance_m: 6.6e-5}
    summing: !RodEndClearance {clearance_m: 6.6e-5}
    input: !RodEndClearance {clearance_m: 6.6e-5}
  simulation:
    duration_s: 60.0
    # Radau3 (L-stable): the PCU piston's seal damping on its 4.5 kg makes a -1e4 1/s pole that
    # holds explicit RK3 to 2.4e-4 s steps (bench.py docstring, yaw-drake bench). Max step
    # 10 ms: longer steps in the rest are rejected at the rod-end contacts more often than they
    # pay (60 s: 208k evaluations, 0.0012 deg off an RK3 1e-6 run; max step 0.1 s: 215k, 0.0039)
    integrator: {integration_scheme: radau3, accuracy: 1.0e-3, max_step_size: 0.01, use_error_control: true}

rudder_doublet:
  description: >
    Closed-loop rudder doublet by the pedals (yaw_kick case unless flight_case is overridden):
    +-45 N pedal force, 1 s each way, then feet off. Nominal linkage (no friction or
    clearance), hydraulic PCU, hinge moment; the yaw damper is switched by the study.
  base: nominal_friction
  flight_case: yaw_kick
  pilot: !PedalForceProfile
    times_s: [0.0, 0.1, 1.0, 1.2, 2.0, 2.1]
    forces_N: [0.0, 45.0, 45.0, -45.0, -45.0, 0.0]
  actuator: !HydraulicPcu {}
  hinge_moment: !LinearHingeMoment {}
  yaw_damper: !YawDamper {}
  simulation: {duration_s: 20.0}

sustained_pedal:
  description: a sustained pedal force (60 N from 0.5 s on) in flight, to show the washout lets it through
  base: nominal_friction
  flight_case: yaw_kick
  pilot: !PedalForceProfile
    times_s: [0.0, 0.5, 1.0]
    forces_N: [0.0, 0.0, 60.0]
  actuator: !HydraulicPcu {}
  hinge_moment: !LinearHingeMoment {}
  yaw_damper: !YawDamper {}
  simulation: {duration_s: 30.0}

rudder_sweep_takeoff:
  description: >
    Full rudder sweep at a take-off hinge moment (thesis Fig. 4.36): the pedal driven slowly
    to +3.3 in, -3.3 in and back in 20 s; ground at 70 m/s (q = 3.0 kPa) on the assumed linear
    hinge moment; the PCU force against the rudder angle.
  base: nominal_friction
  actuator: !HydraulicPcu {}
  hinge_moment: !LinearHingeMoment {dynamic_pressure_Pa: 3000.0, airspeed_m_per_s: 70.0}
  pilot: !PedalPositionProfile
    times_s: [0.0, 5.0, 15.0, 20.0]
    positions_m: [0.0, 0.08382, -0.08382, 0.0]
  simulation:
    duration_s: 20.0
    integrator: {integration_scheme: radau3, accuracy: 1.0e-3, max_step_size: 0.1, use_error_control: true}

# ---------------------------------------------------------------------------------------------
# Generic rigs for records of the user's (``# maneuver: ground`` / ``flight``): no schedule of
# their own; the record's measured pilot input (and aileron, where measured) drives them.
ground:
  description: >
    The validated ground rig of the pedal-release tests (thesis 4.4.6; pedal_release_one_third
    without its schedule): nominal friction, hydraulic PCUs as the thesis' tripled force, no
    aircraft (flight_case ground, no yaw damper, turbulence or gravity). The pedal is held at
    neutral by the rig's leg (position-driven, never released): a record's measured pedal
    input replaces it.
  base: nominal_friction
  actuator: !HydraulicPcu {}
  pilot: !PedalPositionProfile {times_s: [0.0], positions_m: [0.0]}
  flight_case: ground
  yaw_damper: !NoYawDamper {}
  turbulence: !NoTurbulence {}
  accelerations: !NoGravity {}
  aileron: !NoAileron {}
  simulation: {duration_s: 3.0}

flight:
  description: >
    The closed loop of a flight case (kick_and_rest without its schedule, clearances and
    turbulence): 275 kt at 15,000 ft (yaw_kick case unless flight_case is overridden), nominal
    friction, hydraulic PCU, hinge moment with its sideslip term, both yaw dampers on,
    turbulence off, ailerons neutral. Feet off the pedals (zero pedal force): a record's
    measured pilot input (and aileron) replaces it.
  base: nominal_friction
  flight_case: yaw_kick
  pilot: !PedalForceProfile {times_s: [0.0], forces_N: [0.0]}
  actuator: !HydraulicPcu {}
  hinge_moment: !LinearHingeMoment {}
  yaw_damper: !YawDamper {}
  turbulence: !NoTurbulence {}
  aileron: !NoAileron {}
  simulation: {duration_s: 10.0}

# ---------------------------------------------------------------------------------------------
# Thesis chapter 5 (the yaw-kick study, docs/chapter5.md): scenarios that define the kick responses
# (kick: ..., yaw_drake/model/kick.py). Every amplitude and duration the thesis does not print
# is assumed and says so.
ch5_kick:
  description: >
    Thesis ch. 5 combined model (sec. 5.3.3) at the Table 5.4 trial 12 levels (cable static
    ratio 1.4, valve 1.05, summing clearance 0.0104 in, input-mechanism clearance 0.0052 in), in
    the thesis' two-step replay (sec. 5.2.2): 275 kt at 15,000 ft (yaw_kick case), light Von
    Karman turbulence, both yaw dampers on, aircraft accelerations on every body (Eqn. 22),
    hinge moment of rudder angle only. Pedal driven in displacement throughout (a "Pedal
    Displacement Curve", Fig. 5.5, illegible): assumed 0 -> 1 in over 0.5-1.5 s, held, back to
    neutral by 3.8 s (the end of the pedal input in Fig. 5.16's timeline), held there to the
    end (straight-and-level flight: a pedal held off neutral with no aileron would put the
    aircraft into a spiral). Friction: the Fig. 4.11 distribution of nominal_friction, transition velocity 0.4 in/s
    and maximum stiction deformation 0.0002 in local to each joint (sec. 5.3.2.1), added
    (connection) friction static ratio 1.2 (assumed, nominal_friction's), stiction damping
    critical for each joint's body. Clearances at the thesis' places (Fig. 4.24, T:2166-2172:
    none past the secondary feel unit): the lumped summing mechanism on rods.summing (aft
    quadrant to torque tube), the input mechanism (pedals to the forward quadrant) on rods.front;
    the torque tube / PCU input rod rigid. The kick responses against the twin without
    clearance and stiction (Coulomb kept), after the pedal motion (t >= 4 s).
  base: nominal_friction
  flight_case: yaw_kick
  pilot: !PedalPositionProfile
    times_s: [0.0, 0.5, 1.5, 2.5, 3.8]
    positions_m: [0.0, 0.0, 0.0254, 0.0254, 0.0]
  actuator: !HydraulicPcu
    friction: !ValveStiction {static_N: 4.2034}
    # F2 valve static ratio 1.05 x the PCU code's 0.9 lbf (4.003 N) dynamic; 25.2 lbf*s/in viscous,
    # 0.4 in/s and 0.0002 in local to the spool (ValveStiction defaults; location: assumed spool)
  hinge_moment: !LinearHingeMoment {C_h_beta_per_rad: 0.0}
  yaw_damper: !YawDamper {}
  turbulence: !VonKarmanLateral {sigma_m_per_s: 1.0, seed: 1}
  # light turbulence at 15,000 ft (MIL-F-8785C: ~1-1.5 m/s); the thesis gives no level
  accelerations: !AircraftAccelerations {flight_case: yaw_kick}
  rods:
    front: !RodEndClearance {clearance_m: 1.3208e-4}     # F4 input mechanism, 0.0052 in (2 joints lumped)
    summing: !RodEndClearance {clearance_m: 2.6416e-4}   # F3 summing mechanism, 0.0104 in (4 joints lumped)
  friction:
    referred_to: joint
    forward_cable: !AdamsFriction {mu_static: 1.4, mu_dynamic: 1.0, preload: 6.67, transition_velocity: 0.01016, max_stiction_deformation: 5.08e-6, stiction_damping_ratio: 1.0}
    aft_cable: !AdamsFriction {mu_static: 1.4, mu_dynamic: 1.0, preload: 4.45, transition_velocity: 0.01016, max_stiction_deformation: 5.08e-6, stiction_damping_ratio: 1.0}
    pedal: !AdamsFriction {mu_static: 1.2, mu_dynamic: 1.0, preload: 2.22, transition_velocity: 0.01016, max_stiction_deformation: 5.08e-6, stiction_damping_ratio: 1.0}
    summing: !AdamsFriction {mu_static: 1.2, mu_dynamic: 1.0, preload: 2.22, transition_velocity: 0.01016, max_stiction_deformation: 5.08e-6, stiction_damping_ratio: 1.0}
    input_link: !AdamsFriction {mu_static: 1.2, mu_dynamic: 1.0, preload: 1.33, transition_velocity: 0.01016, max_stiction_deformation: 5.08e-6, stiction_damping_ratio: 1.0}
  kick: {loop: two_step, after_s: 4.0, keep_coulomb: true}
  simulation:
    duration_s: 20.0
    integrator: {integration_scheme: radau3, accuracy: 1.0e-3, max_step_size: 0.01, use_error_control: true}

ch5_kick_closed_loop:
  description: ch5_kick in the closed loop (rudder -> aircraft -> yaw damper) instead of the two-step replay
  base: ch5_kick
  kick: {loop: closed}

ch5_kick_yd_off:
  description: >
    ch5_kick with the yaw damper off (sec. 5.3.3.2, Fig. 5.17) as the thesis most likely ran it:
    the aircraft data as recorded with the damper on, the prescribed actuator motion removed
    (kick.prescribe_yaw_damper false; yaw_damper=!NoYawDamper {} regenerates step 1 without it)
  base: ch5_kick
  kick: {prescribe_yaw_damper: false}

ch5_kick_gravity:
  description: ch5_kick with 1 g down on every body instead of the aircraft accelerations (sec. 5.3.3.3, Fig. 5.18)
  base: ch5_kick
  accelerations: !OneGDown {}

ch5_kick_input_at_pcu:
  description: >
    ch5_kick with the input-mechanism clearance at the earlier placement of this model, the
    torque tube / PCU input rod (rods.input, downstream of the mixer), and the pedal-side rod rigid
  base: ch5_kick
  rods:
    front: !RigidConnection {}
    input: !RodEndClearance {clearance_m: 1.3208e-4}
