base: combined_open_loop
description: >
  Thesis Table 5.4's 2^4 design (S4) in the closed loop the thesis could not run: rudder,
  aircraft and yaw damper in one loop, so the rudder's motion reaches the aircraft and the yaw
  damper answers it. Same factors, levels, objective and "without" twin (one closed-loop run
  with clearance and stiction off, shared) as combined_open_loop; the thesis' Table 5.4 (from
  its two-step replay) beside it. `yaw-drake doe --compare combined_open_loop combined` sets
  the two loops side by side.
scenario: ch5_kick_closed_loop
