"""Imperial-to-SI conversions, used only at the edges
(parameters quoted from the thesis, reports)."""
import math

INCH = 0.0254                  # m
FOOT = 0.3048                  # m
LBF = 4.4482216152605          # N
LBM = 0.45359237               # kg
PSI = 6894.757293168           # Pa
KNOT = 0.514444444             # m/s
DEG = math.pi / 180.0          # rad
G0 = 9.80665                   # m/s^2
LBF_IN = LBF * INCH            # N*m
LBF_PER_IN = LBF / INCH        # N/m
LBF_S_PER_IN = LBF / INCH      # N*s/m
IN3 = INCH ** 3                # m^3
