# Built-in flight case "yaw_kick": the thesis' yaw-kick flight condition (sec. 5.2.2),
# 275 KCAS at 15,000 ft ISA, with the cruise case's mass, inertias, geometry and
# non-dimensional derivatives (Mach effects neglected). Format: docs/flight-cases.md.
name: yaw_kick
description: "275 KCAS at 15,000 ft ISA (sec. 5.2.2) = 175.6 m/s TAS (341 KTAS, M 0.545); same mass, geometry and non-dimensional derivatives as cruise (Mach effects neglected)"
airspeed: {kind: CAS, value: 275.0, unit: kt, source: "sec. 5.2.2 (275 KCAS)"}
altitude: {value: 15000.0, unit: ft, source: "sec. 5.2.2 (15,000 ft ISA)"}
# density: not given, ISA at the altitude
mass: {value: 15321.9, unit: kg, source: "as cruise: App. E.2 Table E.2, medium weight"}
pitch_attitude: {value: 0.0, unit: rad, source: "as cruise: assumed: level flight, stability axes"}
inertia:
  Ixx: {value: 9.0e+4, unit: kg*m^2,
        source: "as cruise: assumed: radius of gyration 0.25 b/2, business jet (Roskam Part V range)"}
  Izz: {value: 3.0e+5, unit: kg*m^2, source: "as cruise: assumed: radius of gyration ~0.44 (b+l)/4"}
  Ixz: {value: 0.0, unit: kg*m^2,
        source: "as cruise: assumed: principal stability axes (the thesis' A has no coupling)"}
geometry:
  wing_area: {value: 48.31, unit: m^2, source: "as cruise: assumed: Challenger-600-class business jet"}
  span: {value: 19.61, unit: m, source: "as cruise: assumed: same class"}
  sensor_station: {value: [8.0, 0.0, -0.5], unit: m,
                   source: "as cruise: assumed: pilot seat relative to c.g., body axes (x fwd, y right, z down)"}
derivatives:     # per rad; p and r made non-dimensional by b/(2 U0)
  C_y_beta: {value: -1.169, unit: 1/rad, source: "as cruise: from A[beta,beta] = -0.14 (legible)"}
  C_y_p: {value: 0.0, unit: 1/rad, source: "as cruise: from A[beta,p] = 0 (legible)"}
  C_y_r: {value: 1.857, unit: 1/rad,
          source: "as cruise: from A[beta,r] = -0.99 (legible) = C_y_r term - 1; large, see docstring"}
  C_y_da: {value: 0.03649, unit: 1/rad, source: "as cruise: from B[beta,aileron] = 0.00437 (legible)"}
  C_y_dr: {value: 0.2714, unit: 1/rad, source: "as cruise: from B[beta,rudder] = 0.0325 (legible)"}
  C_l_beta: {value: -0.1435, unit: 1/rad,
             source: "as cruise: solved: L_beta = -12.51 1/s^2 (illegible in the OCR)"}
  C_l_p: {value: -0.6097, unit: 1/rad, source: "as cruise: from A[p,p] = -2.39 (legible)"}
  C_l_r: {value: 0.6760, unit: 1/rad,
          source: "as cruise: solved: L_r = 2.65 1/s (illegible); large, see docstring"}
  C_l_da: {value: 0.1094, unit: 1/rad, source: "as cruise: from B[p,aileron] ~ 9.538 (partly legible)"}
  C_l_dr: {value: 0.04427, unit: 1/rad, source: "as cruise: from B[p,rudder] ~ 3.86 (doubtful reading)"}
  C_n_beta: {value: 0.07079, unit: 1/rad, source: "as cruise: solved: N_beta = 1.852 1/s^2 (illegible)"}
  C_n_p: {value: -0.2109, unit: 1/rad, source: "as cruise: solved: N_p = -0.248 1/s (illegible)"}
  C_n_r: {value: -0.1871, unit: 1/rad, source: "as cruise: from A[r,r] = -0.22 (legible)"}
  C_n_da: {value: 0.002531, unit: 1/rad,
           source: "as cruise: from B[r,aileron] ~ 0.0662 (doubtful reading, sign as printed)"}
  C_n_dr: {value: -0.1032, unit: 1/rad, source: "as cruise: from B[r,rudder] = -2.7 (legible)"}
