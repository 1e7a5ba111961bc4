# Coupled motion and foothold planner (paper Sec. IV; planners/coupled/coupled_planner.h).
# Sources: "paper" = the paper's section/equation; "authors" = their stfo/dwl code
# (reference/hyq-and-authors-parameters.md §2.3); "ours" = chosen here. The paper publishes
# neither the bounds nor the soft-constraint weights. Measurements: docs/coupled-planner.md.

preview:
  # Cart-table height h of (2)-(3), m: CoM above the CoP and trunk above the support plane. Ours:
  # HyQ's stance (authors 0.55, xpp 0.58); docs/coupled-planner.md#preview-model-parameters.
  body_height: 0.58
  # Phase-duration bounds of the schedule (8), s. Ours; stance may be 0 (paper Sec. IV-A2). The
  # swing's lower bound includes load_transfer: 0.45 s is a 0.35 s foot motion, which the WBC
  # tracks (swing RMS 0.3-0.4 cm); 0.5 s before issue 27, 0.4 measured faster but less sure on the
  # sensed stones, docs/coupled-planner.md#walking-speed.
  stance_duration: [0.0, 0.8]
  swing_duration: [0.45, 0.9]
  # CoP-shift bound |δp_x|, |δp_y| per phase (horizontal frame), m. Ours: ~1/3 of the polygon.
  cop_shift: [0.3, 0.5]
  # Foothold region x × y, m: paper Sec. VI-A ("20 cm × 23.5 cm to 34 cm × 28 cm"), Fig. 7.
  foothold_region: [0.34, 0.28]
  # Swing foothold variables: "com" (authors' footshift from the CoM) or "liftoff" (ours: step from
  # the lift-off position). Ours: measured, see docs/coupled-planner.md#preview-model-parameters.
  foothold_variable: liftoff
  # Bounds of the "liftoff" step (horizontal frame), m: x back/forward, |y|. Ours (region + one
  # cycle's CoM travel).
  step_x: [-0.15, 0.65]
  step_y: 0.25
  # Four-feet-down end of every swing phase, s. Ours: room for the WBC's 0.1 s contact ramps.
  load_transfer: 0.1
  # Hip-to-foot distance limit, fraction of the leg's full length (0.67 m). Ours: measured on the
  # stairs, see docs/coupled-planner.md#preview-model-parameters.
  max_leg_extension: 0.9
  # Stability margin r of eq. (7) and the CoP constraint (13), m: paper Sec. VI-A/B.
  stability_margin: 0.1
  # Swing apex above the higher end point, m: authors' FootSplinePatternGenerator step_height.
  step_height: 0.1
  # Foot clearance over the terrain between lift-off and touch-down, m. Ours: clears a 14 cm riser.
  clearance: 0.08
  # Terrain samples along the lift-off → touch-down segment for that clearance. Ours.
  clearance_samples: 24

cost:
  # Weights of eq. (9): velocity (10), terrain (12), CoM energy / MCoT (11): paper Sec. VI-A.
  velocity_weight: 300.0
  terrain_weight: 30.0
  # cot_weight: 10 before issue 27; 2 lets the planner take the longer, faster steps the command
  # asks for (docs/coupled-planner.md#walking-speed).
  cot_weight: 2.0
  # Soft constraints weight·‖violation‖₂ + offset (authors' Constraint::computeSoft, default weight
  # 10000); offsets: paper Sec. VI-A "higher weights and a high offset cost".
  cop_constraint:           # (13): CoP inside the support polygon shrunk by r
    weight: 10000.0         # authors' default weight
    offset: 1000.0          # ours: far above any feasible cost (≈ 10–60)
  model_constraint:         # (14): pendulum vector x − p at each phase end
    weight: 10000.0         # authors' default weight
    offset: 1000.0          # ours
    max_length: 0.65        # ‖x − p‖ ≤, m. Ours: h = 0.58 plus a horizontal offset ≤ 0.29 m
    max_lean: 0.25          # atan(|x − p|_axis / h) ≤, rad. Ours: |ẍ| = ω²|x − p| ≤ 4.3 m/s²
  terrain_constraint:       # terrain boundary (paper Sec. VI-A)
    threshold: 0.8          # paper: "higher than 80 % of its maximum value" (T_max = 1)
    weight: 1000.0          # ours, hand-tuned as the paper: below the CoP/model constraints
    offset: 500.0           # ours
    # Half width of the square a foothold's cost is the maximum over, m. Ours: measured, see
    # docs/coupled-planner.md#terrain-constraint.
    footprint: 0.0
    # Extra violation per metre from the nearest cheap cell, 1/m. Ours: measured (30 not kept),
    # see docs/coupled-planner.md#terrain-constraint.
    distance_gain: 1.0
  reach_constraint:         # ours: every stance foot reachable while the body moves on
    weight: 10000.0         # authors' default weight
    offset: 1000.0          # ours
    # |foot − (CoM + stance frame)| per axis (horizontal frame), m. Ours: from HyQ's leg IK, see
    # docs/coupled-planner.md#reach-and-hfe-constraints.
    box: [0.30, 0.20]
    # Every foot's HFE this far inside its range at every phase end, rad. Ours: measured on the
    # stairs, see docs/coupled-planner.md#reach-and-hfe-constraints.
    hfe_margin: 0.05
    # The swing leg's HFE along its path this far inside its range, rad. Ours: measured, see
    # docs/coupled-planner.md#reach-and-hfe-constraints.
    swing_hfe_margin: 0.0
    # Peak vertical speed of a swing foot (3.75 × the height from the lower end point to the apex
    # ÷ the foot's motion time), m/s (0 = off). Ours, issue 27: the knee's speed follows it, ~5
    # rad/s per m/s (pallet: 2.25 m/s → 11.6 rad/s, 3.0 → 14.7), so 2.2 keeps the hydraulic joints'
    # 12 rad/s (models/hyq/hyq.xml); docs/coupled-planner.md#walking-speed.
    max_swing_vertical_speed: 2.2
  shin_constraint:          # ours: the shins clear edges; docs/coupled-planner.md#shin-constraint
    # (1) at touch-down the terrain within `length` on the shin's side rises at most `step`.
    length: 0.15            # m
    step: 0.06              # m
    # (2) at every phase end each shin, sampled at `samples` points, stays `clearance` above.
    clearance: 0.03         # m: the shin capsule's radius (0.02) plus a centimetre
    samples: 4              # ours: 6 cm apart along a 45° shin

solver:                     # CMA-ES (optim::CmaEs); boxes scaled to [0, 10] (authors' linScaling)
  # λ of the warm and forward runs, λ0 of the cold retries (IPOP doubles it). Ours (authors: λ 1850,
  # σ 0.85, Sec. VI-A): measured, see docs/coupled-planner.md#population-sizes-and-caps.
  lambda: 24
  lambda_retry: 48
  # Parents μ = ⌊λ·parent_fraction⌋ (Hansen's default 0.5). Ours: measured, see
  # docs/coupled-planner.md#a-third-of-lambda-as-parents.
  parent_fraction: 0.34
  sigma_warm: 0.3           # ours: 10 % of each box around the previous solution
  sigma_cold: 3.0           # ours: the retry when the warm run ends infeasible
  # Generation cap of the warm and forward runs. Ours: measured, see
  # docs/coupled-planner.md#population-sizes-and-caps.
  max_generations: 120
  # Generation cap of a retry, over its IPOP restarts. Ours: measured, see
  # docs/coupled-planner.md#population-sizes-and-caps.
  max_generations_retry: 300
  retry_restarts: 4         # ours: IPOP restarts of the retry (the authors' max_restarts 10)
  seed: 1                   # random seed of the solver (ours; `quadstep bench --seeds` varies it)
  # Generations between eigendecompositions of C (0 = Hansen's lazy rule). Ours: measured, see
  # docs/coupled-planner.md#eigendecomposition-gap.
  min_eigen_gap: 8
  # TolFun (optim::CmaEsOptions::f_tolerance): stop when the recent best costs span less. Ours.
  f_tolerance: 1.0e-9
  # Stop a feasible run whose best improved by ≤ stagnation_tolerance (relative) over the last N
  # generations (0 = off). Ours: measured, see docs/coupled-planner.md#stopping-rules.
  stagnation_generations: 0
  stagnation_generations_retry: 30
  stagnation_tolerance: 1.0e-2
  # Forward run taken if its footholds advance forward_margin further (m), skipped if the warm one
  # leads by forward_skip_lead (m). Ours: see docs/coupled-planner.md#forward-run-and-its-skip.
  forward_margin: 0.05
  forward_skip_lead: 0.05
  # A retry stops at its first feasible sample and a warm run polishes from there. Ours: measured,
  # off, see docs/coupled-planner.md#retry-polish.
  retry_polish: false
  # Repair the infeasible footholds and run a warm run before a cold retry; repair_extent = the
  # searched box, in foothold regions. Ours: measured, see docs/coupled-planner.md#retry-repair.
  retry_repair: true
  repair_extent: 1.0
  # Warm start from the previous cycle's learned covariance. Ours: measured, see
  # docs/coupled-planner.md#carried-covariance.
  carry_covariance: true
  # Branch and bound: complete only candidates that can be among a generation's μ best. Ours:
  # same head as the exact run, see docs/coupled-planner.md#branch-and-bound.
  bound_evaluations: true

horizon:
  # Commanded speed along the course, m/s (`--speed`). Ours, issue 27: the paper's Table II walked
  # 9–13 cm/s; at 0.2 the planner walks 16 cm/s on flat ground and slows where the terrain makes
  # it (walking-speed medians over seeds 1-20: stones 12.5, pallet 13.7, gap25 12.0, full stairs
  # 12.7 cm/s); 0.1 before. Faster commands cost crossings: docs/coupled-planner.md#walking-speed.
  speed: 0.2
  # Command (goal − CoM)/approach_time capped at `speed`, s: slows at the goal. Ours (~half a
  # cycle; 2.0 before issue 27: at 0.2 m/s it slowed 0.4 m before the goal).
  approach_time: 1.0
  # Stop when the predicted CoM is this close to the goal or the goal line, m. Ours (task: 5–10 cm).
  goal_tolerance: 0.05
  # Final four-foot phase: the CoM to rest at the goal, s. Ours.
  stop_duration: 1.5
  # After an infeasible cycle: a four-foot phase to rest, then replan from rest, s. Ours.
  hold_duration: 0.8
  max_holds: 3              # ours: consecutive holds before the planner gives up
  max_course_time: 150.0    # ours: planned seconds before it gives up
  # Stall rule (RecedingPlanner, StallParams; ours, issue 22): give up ("stalled") when the planned
  # CoM has advanced along the course by less than stall_progress over the last stall_time of
  # planned time or the last stall_cycles optimizations (0 = that window off).
  stall_progress: 0.05      # m, ours: half a phase of walking at 0.1 m/s
  stall_time: 20.0          # s of planned time, ours: ends a stall within 30 s of its last progress
  stall_cycles: 0           # optimizations, ours: off (the time window decides)
  # Four-foot launch phase from rest, s. Ours: see docs/coupled-planner.md#preview-model-parameters.
  launch_duration: 1.0
  # Command feedback: the velocity cost's speed corrected by at most ± this fraction of `speed`
  # (0 = off). Ours: measured, see docs/coupled-planner.md#command-feedback.
  max_speed_correction: 0.3
  # Phases committed per optimization: paper Sec. IV-B1 / authors num_controls_ = 1.
  commit_phases: 1
