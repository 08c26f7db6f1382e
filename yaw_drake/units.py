"""Imperial-to-SI conversions, used only at the edges
(parameters quoted from the thesis, reports)."""
import math

from .errors import InputError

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


# ---------------------------------------------------------------------------
# Units a user writes (a channel map, a flight case): parsed by pint, converted to SI here.
_REGISTRY = None


def registry():
    """The one pint UnitRegistry (built on first use: it costs ~0.3 s)."""
    global _REGISTRY
    if _REGISTRY is None:
        import pint
        _REGISTRY = pint.UnitRegistry()
        if "%" not in _REGISTRY:    # '%' as a unit (pint >= 0.21 knows it; redefining warns)
            _REGISTRY.define("percent = 0.01 = %")
    return _REGISTRY


def si_factor(unit: str, si_unit: str, where: str):
    """(factor, offset) with value_SI = factor * value + offset, for a value written in ``unit``
    where ``si_unit`` (a pint expression: "m", "N", "rad/s", "s", "degC"...) is expected.
    An offset arises only for temperature scales. Bad or mismatched units: ``InputError`` naming
    ``where``."""
    import pint
    ureg = registry()
    text = str(unit).strip()
    try:
        q = ureg.Quantity(1.0, ureg.parse_units(text) if text not in ("", "1") else "")
        q0 = ureg.Quantity(0.0, q.units)
        one = q.to(si_unit).magnitude
        zero = q0.to(si_unit).magnitude
    except pint.errors.DimensionalityError:
        dim = ureg.parse_units(text).dimensionality if text else "dimensionless"
        raise InputError(where, f"unit '{text}' is a {dim}, not a "
                                f"{ureg.parse_units(si_unit).dimensionality} "
                                f"(expected something like {si_unit})") from None
    except (pint.errors.UndefinedUnitError, pint.errors.DefinitionSyntaxError,
            AttributeError, TypeError, ValueError, AssertionError) as e:
        raise InputError(where, f"unknown unit '{text}' ({type(e).__name__}: pint does not "
                                f"know it; e.g. lbf, in, mm, deg, deg/s, %, ms, min)") from None
    return float(one - zero), float(zero)
