# The rig's data system -> yaw-drake (docs/measured-data.md). value = scale * unit->SI + offset
time: {column: Time, unit: ms}
channels:
  pedal_force_N: {column: PED_FORCE, unit: lbf, scale: -1.0}   # load cell reads pull positive
  pedal_pos_m:   {column: PED_POS, unit: in}
  rudder_deg:    {column: RUD_POS, unit: deg}
  pcu_xa_m:      {column: PCU_XA, unit: mm, offset: 0.0}
metadata: {maneuver: pedal_release, flight_case: ground, yaw_damper: "off", turbulence: "off",
           source: "rig 2 data system, run 14 (yaw-drake synth, rewritten)"}
