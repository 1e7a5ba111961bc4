# The paper's own numbers, the only hand-typed figures of `quadstep report` (issue 24 item 6).
# Source: the paper (shared/paper/coupled-planning-terrain-mapping-wbc.md), Sec. VI-A "Decoupled
# and coupled planning", TABLE II ("Number of footholds, averaged walking speed and normalized
# MCoT ... All the results are computed from simulations"), and the text below it for success and
# foothold error. Coup. = coupled, Dec. = decoupled.
source: >-
  Mastalli et al., "Motion planning for quadrupedal locomotion: coupled planning, terrain mapping
  and whole-body control" (T-RO 2020), Sec. VI-A, Table II; success and foothold error from the
  text of Sec. VI-A
notes: >-
  The paper's success: 90 % for the coupled planner on the stepping stones, 30 points above the
  decoupled planner; its foothold error "on average around 2 cm, half compared with the decoupled
  planner" (Sec. VI-A), over all terrains. Its MCoT/speed is the planner's point-mass estimate
  (11) normalized by speed; ours is from the simulated joints unless the column says otherwise.
rows:
  stepping_stones:
    label: S. Stones
    footholds: {coupled: 31, decoupled: 38}
    speed_cm_s: {coupled: 11.16, decoupled: 6.29}
    mcot_per_speed_s_cm: {coupled: 13.20, decoupled: 11.43}
    success: {coupled: 0.90, decoupled: 0.60}   # Sec. VI-A text: 90 %, +30 % over the decoupled
    foothold_error_cm: {coupled: 2.0, decoupled: 4.0}  # Sec. VI-A text, all terrains
  pallet:
    label: Pallet
    footholds: {coupled: 35, decoupled: 36}
    speed_cm_s: {coupled: 9.23, decoupled: 6.92}
    mcot_per_speed_s_cm: {coupled: 13.21, decoupled: 11.70}
    foothold_error_cm: {coupled: 2.0, decoupled: 4.0}
  stairs:
    label: Stairs
    footholds: {coupled: 21, decoupled: 23}
    speed_cm_s: {coupled: 12.79, decoupled: 11.26}
    mcot_per_speed_s_cm: {coupled: 10.22, decoupled: 6.24}
    foothold_error_cm: {coupled: 2.0, decoupled: 4.0}
  gap:
    label: Gap
    footholds: {coupled: 18, decoupled: 24}
    speed_cm_s: {coupled: 12.76, decoupled: 9.00}
    mcot_per_speed_s_cm: {coupled: 9.05, decoupled: 6.84}
    foothold_error_cm: {coupled: 2.0, decoupled: 4.0}
