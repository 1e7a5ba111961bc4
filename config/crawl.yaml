# ScriptedCrawl: a statically and dynamically (ZMP) stable crawl used to prove the whole-body controller before the
# real planners exist (planners/scripted_crawl.h). Not a parameter set of the paper; where a
# value comes from the paper or the authors' code it says so.

# Maximum foot displacement per step in the horizontal plane, m. Steady-state body speed is
# step_length / (4·swing_duration + 2·com_shift_duration + 2·load_transfer_duration)
# = 0.22 / 2.4 s ≈ 9.2 cm/s, ≈ 8.2 cm/s over a 3 m plan with its start and end (the crawl must
# reach ≥ 8 cm/s). A foot then ranges ±3/8·0.22 = ±8 cm about its nominal x, inside the
# authors' footstep search window (x ∈ [−0.225, 0.225] around the stance, dwl properties.yaml).
step_length: 0.22

# Swing duration, s. The paper's decoupled planner used 0.5–0.7 s (Sec. VI), the xpp example
# 0.6 s; shorter here for speed (the foot travels 0.22 m with a 0.1 m apex, well within HyQ's
# 12 rad/s joint velocity limit).
swing_duration: 0.4

# 4-foot phase before a swing that moves to the diagonal partner of the previous one (LF → RH,
# RF → LH), s: the CoM must cross the band of width 2·stability_margin around the shared
# diagonal, which only a 4-foot phase allows. The paper's schedule has its two 4-leg stance
# phases exactly there (Sec. IV-A2). Longer is gentler: the peak CoM acceleration of the
# default crawl is ≈ 3 m/s² (≈ 2.5 with swing_duration 0.45).
com_shift_duration: 0.3

# 4-foot phase before a swing whose support triangle the CoM is already in (hind then front
# foot on the same side), s: only load transfer, so the controller can ramp the lifting leg's
# normal force down (Reference::time_to_liftoff) and the landed leg's up.
load_transfer_duration: 0.1

# First 4-foot phase (the CoP steps back to launch the CoM) and last one (the CoP moves to the
# centre of the four feet; a settle phase of 5 cart-table time constants follows), s.
final_shift_duration: 0.6

# Swing apex above the higher end point, m (FootSplinePatternGenerator default step_height 0.1,
# reference Sec. 2.3).
step_height: 0.1

# Distance of the planned CoP (cart-table ZMP) inside every edge of the 3-foot support
# triangle, m; the CoM projection, smoother than the CoP, stays inside the triangle as well.
# The xpp ZMP optimizer used 0.05–0.1 m per edge (reference Sec. 3); the margin also absorbs the
# CoP shift from trunk moments, eq. (7).
stability_margin: 0.06

# CoM height above the terrain under it, m (the cart-table height of the xpp example, 0.58 m;
# HyQ's default stance puts the feet 0.55 m below the base, dwl properties.yaml).
body_height: 0.58

# Foot sphere radius, m (HyQ URDF: 0.02175). Foothold z = terrain height + foot_radius.
foot_radius: 0.02175

# Swing order, repeated: the paper's preview schedule (Sec. IV-A2: stance, LH, LF, stance, RH,
# RF). dwl's locomotion pattern LF → RH → RF → LH is the same cyclic sequence started at LF.
gait_order: [lh, lf, rh, rf]

# Nominal stance, foot (x, y) in the base frame, m: HAA origins (±0.3735, ±0.207) widened to
# the authors' stance (dwl properties.yaml: ±0.36, ±0.32), rounded to ±0.37, ±0.33.
nominal_stance:
  lf: [0.37, 0.33]
  rf: [0.37, -0.33]
  lh: [-0.37, 0.33]
  rh: [-0.37, -0.33]
