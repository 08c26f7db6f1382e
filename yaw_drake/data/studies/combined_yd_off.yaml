base: combined_open_loop
description: >
  Thesis sec. 5.3.3.2 (S5, Fig. 5.17): the combined 2^4 design with the yaw damper inactive,
  in the two-step replay (the prescribed yaw-damper actuator motion removed, which the
  reading of docs/thesis-notes.md (sec. 5.3, S5) finds likelier than regenerated aircraft data).
scenario: ch5_kick_yd_off
thesis:
  source: "sec. 5.3.3.2, Fig. 5.17 (T:3166-3180)"
  runs: []
  main_effects: null
  interactions: null
  findings:
    - "with the yaw damper inactive the kick disappears (T:3166-3171)"
    - "reading: the yaw-damper motion releases the energy stored in the linkage (structural vibration could too, T:3173-3180)"
