"""What both plants' wirings share (``build`` for the full linkage, ``build_simplified`` for the
two-mass plant): the yaw damper with its mixer, and the signals every run logs, exported under
the same names from the same Blocks, so that the loggers and the records look the same on
either plant."""
from ..engine.blocks import Wiring
from ..systems.rod import Mixer
from ..systems.yaw_damper import YawDamper, YawDamperBlock

# Signals every run logs, by name (SI; names as in the measured-data CSV where they exist) ->
# the Block output each is exported from
LOGGED = {"pedal_force_N": "pilot.pedal_force", "cable_tensions_N": "cables.tensions",
          "piston_force_N": "actuator.piston_force", "pcu_pressures_Pa": "actuator.pressures"}
# ... and those of the yaw damper, when the scenario has one: its actuator's displacement (m)
# and rate (m/s)
YAW_DAMPER_LOGGED = {"yd_cmd_m": "yaw_damper.yd_command",
                     "yd_cmd_rate_mps": "yaw_damper.yd_command_rate"}


def add_yaw_damper(w: Wiring, params: YawDamper, ratio4: float, offset_to: str):
    """The yaw damper (exported input ``yaw_rate``, rad/s) and its mixer (``ratio4``: input-rod
    offset per m of yaw-damper actuator), the mixer's offset into ``offset_to``
    ("block.port"); the damper's signals exported (``YAW_DAMPER_LOGGED``)."""
    w.add("yaw_damper", YawDamperBlock(params))
    w.export_input("yaw_rate", 1, "yaw_damper.yaw_rate")
    w.add("mixer", Mixer(ratio4))
    w.connect("yaw_damper.yd_command", "mixer.yd_command")
    w.connect("yaw_damper.yd_command_rate", "mixer.yd_command_rate")
    w.connect("mixer.offset", offset_to)
    for name, src in YAW_DAMPER_LOGGED.items():
        w.export_output(name, src)


def export_logged(w: Wiring):
    """Export the signals every run logs (``LOGGED``) from the Wiring's Blocks."""
    for name, src in LOGGED.items():
        w.export_output(name, src)
