# Built-in flight case "cruise": the thesis' cruise point (App. E.2) and the lateral
# derivatives back-computed from its A and B matrices (how: the docstring of
# yaw_drake/systems/aircraft.py). Format: docs/flight-cases.md.
name: cruise
description: "36,000 ft, Mach 0.8 (App. E.2: 11,278 m, 218.1 m/s), medium weight; thesis A, B"
airspeed: {kind: TAS, value: 218.1, unit: m/s,
           source: "App. E.2; g/U0 = 0.045 in A confirms it (ISA Mach 0.74; thesis says 0.8)"}
altitude: {value: 11278.0, unit: m, source: "App. E.2 (36,000 ft)"}
# density: not given, ISA at the altitude (0.3483 kg/m^3 at 11,278 m)
mass: {value: 15321.9, unit: kg, source: "App. E.2 Table E.2, medium weight"}
pitch_attitude: {value: 0.0, unit: rad, source: "assumed: level flight, stability axes"}
inertia:
  Ixx: {value: 9.0e+4, unit: kg*m^2,
        source: "assumed: radius of gyration 0.25 b/2, business jet (Roskam Part V range)"}
  Izz: {value: 3.0e+5, unit: kg*m^2, source: "assumed: radius of gyration ~0.44 (b+l)/4"}
  Ixz: {value: 0.0, unit: kg*m^2,
        source: "assumed: principal stability axes (the thesis' A has no coupling)"}
geometry:
  wing_area: {value: 48.31, unit: m^2, source: "assumed: Challenger-600-class business jet"}
  span: {value: 19.61, unit: m, source: "assumed: same class"}
  sensor_station: {value: [8.0, 0.0, -0.5], unit: m,
                   source: "assumed: pilot seat relative to c.g., body axes (x fwd, y right, z down)"}
derivatives:     # per rad; p and r made non-dimensional by b/(2 U0)
  C_y_beta: {value: -1.169, unit: 1/rad, source: "from A[beta,beta] = -0.14 (legible)"}
  C_y_p: {value: 0.0, unit: 1/rad, source: "from A[beta,p] = 0 (legible)"}
  C_y_r: {value: 1.857, unit: 1/rad,
          source: "from A[beta,r] = -0.99 (legible) = C_y_r term - 1; large, see docstring"}
  C_y_da: {value: 0.03649, unit: 1/rad, source: "from B[beta,aileron] = 0.00437 (legible)"}
  C_y_dr: {value: 0.2714, unit: 1/rad, source: "from B[beta,rudder] = 0.0325 (legible)"}
  C_l_beta: {value: -0.1435, unit: 1/rad,
             source: "solved: L_beta = -12.51 1/s^2 (illegible in the OCR)"}
  C_l_p: {value: -0.6097, unit: 1/rad, source: "from A[p,p] = -2.39 (legible)"}
  C_l_r: {value: 0.6760, unit: 1/rad,
          source: "solved: L_r = 2.65 1/s (illegible); large, see docstring"}
  C_l_da: {value: 0.1094, unit: 1/rad, source: "from B[p,aileron] ~ 9.538 (partly legible)"}
  C_l_dr: {value: 0.04427, unit: 1/rad, source: "from B[p,rudder] ~ 3.86 (doubtful reading)"}
  C_n_beta: {value: 0.07079, unit: 1/rad, source: "solved: N_beta = 1.852 1/s^2 (illegible)"}
  C_n_p: {value: -0.2109, unit: 1/rad, source: "solved: N_p = -0.248 1/s (illegible)"}
  C_n_r: {value: -0.1871, unit: 1/rad, source: "from A[r,r] = -0.22 (legible)"}
  C_n_da: {value: 0.002531, unit: 1/rad,
           source: "from B[r,aileron] ~ 0.0662 (doubtful reading, sign as printed)"}
  C_n_dr: {value: -0.1032, unit: 1/rad, source: "from B[r,rudder] = -2.7 (legible)"}
