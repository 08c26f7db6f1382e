base: combined_open_loop
description: >
  Thesis sec. 5.3.3.3 (S6, Fig. 5.18): the combined 2^4 design with the acceleration macro set
  to 1 g down instead of the aircraft accelerations of Eqn. 22 (two-step replay).
scenario: ch5_kick_gravity
thesis:
  source: "sec. 5.3.3.3, Fig. 5.18 (T:3184-3191)"
  runs: []
  main_effects: null
  interactions: null
  findings:
    - "with gravity only the kick still starts, slightly smaller and over a shorter time (T:3189-3191); no numbers"
