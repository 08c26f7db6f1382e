base: combined_open_loop
description: >
  Table 5.4's 2^4 design (combined_open_loop, two-step replay) with the thesis' unnamed second
  clearance kept at its maximum in every run, as the thesis did: sec. 5.3.1 fixes the least
  important of its three screened clearances at its maximum "for later experiments", and sec.
  5.3.3.1 recalls that the model "includes a small amount of clearance in all configurations".
  Placed where clearance_screening (S1) puts it, the torque tube / PCU input rod (rods.input),
  at S1's high level, 0.0026 in (one joint, assumed). The thesis also says no pin/bore
  clearance was modelled past the secondary feel unit (sec. 4.3.3.3), which this place is:
  Fig. 4.24 is illegible and the linkage has no other body for it. Compare with
  `yaw-drake doe --compare combined_open_loop combined_open_loop_unnamed_max`.
scenario: ch5_kick
set:
  - "rods.input=!RodEndClearance {clearance_m: 6.604e-5}"   # 0.0026 in, S1's high level
