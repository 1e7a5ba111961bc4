# Coupled motion and foothold planner (paper Sec. IV; planners/coupled/coupled_planner.h).
# Sources: "paper" = the paper's section/equation; "authors" = their stfo/dwl code facts
# (reference/hyq-and-authors-parameters.md §2.3); "ours" = chosen here, with the reason. The
# paper publishes neither the bounds nor the soft-constraint weights (reference §2.3).

preview:
  # Cart-table (pendulum) height h = CoM above the CoP, also the trunk height above the support
  # plane, m. Ours: HyQ's default stance puts the CoM ≈ 0.55–0.58 m above the feet (the authors'
  # nominal stance z −0.55, the xpp example 0.58); same as config/crawl.yaml.
  body_height: 0.58
  # Phase-duration bounds, s. Ours (not published). Stance phases may have zero duration (paper
  # Sec. IV-A2: "assigning a zero duration to different phases"). Swing phases include the load
  # transfer below, so the foot is in the air 0.4–0.8 s (the paper's decoupled planner used
  # 0.5–0.7 s swings, Sec. VI-A).
  stance_duration: [0.0, 0.8]
  swing_duration: [0.5, 0.9]
  # CoP-shift bound |δp_x|, |δp_y| per phase, m (horizontal frame). Ours: about a third of the
  # support polygon's size; larger shifts are rejected by the CoP constraint anyway.
  cop_shift: [0.3, 0.5]
  # Foothold region (footshift box around the stance frame), x × y, m: paper Sec. VI-A
  # ("from 20 cm × 23.5 cm to 34 cm × 28 cm"), Fig. 7.
  foothold_region: [0.34, 0.28]
  # What a swing slot's two foothold variables are. "com" = the authors' footshift (foothold =
  # CoM at the phase end + stance frame + δf; the region above is the variable's box). "liftoff"
  # = ours: the step from the foot's lift-off position, the region above becomes a constraint
  # (reach_constraint). The same footholds; with "liftoff" a foothold stays put in the world
  # while CMA-ES varies the timing and CoP before it, so a 10 cm cheap core of a stone or the
  # far side of a gap stays hit (measured: tests/planners/coupled_planner_test.cc).
  foothold_variable: liftoff
  # Bounds of the "liftoff" step, horizontal frame, m. Ours: a step back of 15 cm to one of 65 cm
  # (the region's 34 cm plus the CoM travel of one cycle at up to 0.1 m/s), ±25 cm sideways.
  step_x: [-0.15, 0.65]
  step_y: 0.25
  # Last part of every swing phase with the four feet down, s. Ours: the WBC ramps a leg's
  # normal force over wbc.contact_ramp.time (0.1 s) after touch-down and before lift-off; the
  # schedule has no stance phase between LH and LF (or RH and RF), so the ramps need this.
  load_transfer: 0.1
  # Trunk height limit (ours): each hip (HFE axis) within this fraction of the leg's full length
  # (the straightest knee in its joint range, 0.67 m for HyQ) of its foot; the trunk is lowered
  # where the support-plane height would stretch a leg further. Measured in closed loop on the
  # stairs: with the trunk pitched 0.2 rad the hind legs reached the knee limit and lifted off.
  # The default posture uses 0.50 m (75 %).
  max_leg_extension: 0.9
  # Stability margin r of eq. (7) and the CoP constraint (13), m: paper Sec. VI-A/B (0.1 m).
  stability_margin: 0.1
  # Swing apex above the higher end point, m: authors' FootSplinePatternGenerator step_height.
  step_height: 0.1
  # Clearance of the foot sphere over the highest terrain point between lift-off and
  # touch-down, m. Ours: 8 cm clears a 14 cm riser edge with the WBC's swing tracking error.
  clearance: 0.08
  # Terrain samples along the straight lift-off → touch-down segment for that clearance. Ours.
  clearance_samples: 24

cost:
  # Weights of eq. (9): velocity command (10), terrain (12), CoM energy / MCoT (11): paper
  # Sec. VI-A, 300 / 30 / 10, the same for every terrain.
  velocity_weight: 300.0
  terrain_weight: 30.0
  cot_weight: 10.0
  # Soft constraints, authors' form weight·‖violation‖₂ + offset (Constraint::computeSoft; its
  # default weight is 10000). Offsets: paper Sec. VI-A "higher weights and a high offset cost".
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
    # Ours: a foothold costs the highest cost at its centre and ±footprint in x and y, m (the
    # foot sphere, 2.2 cm, plus the swing tracking error: in closed loop a front foot planned
    # just past the pallet's 6 cm edge band landed inside it). Off: 0.015 and 0.03 made the
    # closed-loop pallet and stairs worse (fewer feasible cycles, a fall), measured; with the
    # lift-off step variables 0.02 reached 11 of 15 plan-only course × seed goals (0.0: 15 of
    # 15) and the closed-loop gap, stones and pallet failed. The executed foothold error is
    # 0.1–1.2 cm (tests/eval/coupled_closed_loop_test.cc).
    footprint: 0.0
    # Ours, 1/m: a foothold above the threshold also violates by distance_gain × its distance to
    # the nearest cheap cell (CostParams::distance_gain; along 8 directions, up to 0.3 m). At 1
    # a foothold on a stone's rim 1-3 cm from the stone's cheap top gains ~2 cost units by moving
    # there, less than the velocity and MCoT terms differ between candidates: on the stones at
    # seed 1, 24 of 62 warm and forward runs ended with a front foot at cost 1.0, each followed
    # by a cold retry. Measured (plan only, seeds 1-3, with forward_skip_lead 0.05 and
    # retry_polish): 30 takes the stones from 388-499 k evaluations to 199-266 k (0.65-0.80 s) and
    # gap25 from 296-336 k to 150-174 k. Not kept: it pulls footholds to just inside the
    # threshold. Closed loop at 30: exact 25 of 25 (seeds 1-5, highest touch-down 0.53 against
    # 0.48); on the sensed stones 26 of 30 seeds against 27 of 30 at 1, but the failures include
    # falls past the goal (a hind foot tripping on the step up from the last stone) and the
    # `make test` seed 1 (a foothold planned at sensed cost 0.57 on stone 1's rim, exact 1.0);
    # at 20 the exact pallet crossed 3 of 5 (a fall); at 10 and 3 the sensed stones and the
    # exact pallet lost runs too. With mapping's shadow_depth 0 the sensed stones at 30 still
    # crossed 26 of 30 (the same four failures). Footholds near the threshold need a margin
    # first that keeps the step across the gap short (footprint 0.01 held sensed gap25 at seed 1).
    distance_gain: 1.0
  reach_constraint:         # ours: the foothold region bounds the touch-down only; this keeps
    weight: 10000.0         # every stance foot reachable while the body moves on (leg_ik is
    offset: 1000.0          # checked in tests/planners/coupled_planner_test.cc)
    # |foot − (CoM + stance frame)| per axis (horizontal frame), m. Ours, from HyQ's leg IK
    # with joint limits (RobotModel::leg_ik): every corner of this box is reachable at the
    # nominal height and with the trunk 4 cm higher; with it 4 cm lower 4 of the 48 corners
    # fail (HAA limit, foot outwards). The former 0.22 left a 5 mm CoM window for a 38 cm step
    # across gap25's cheap cells (foothold region 0.17 + reach 0.22 against a 0.385 step).
    box: [0.30, 0.20]
    # Every foot's HFE (from the predicted trunk pose and the shin keep-out's knee) at least
    # this far inside HyQ's range at every phase end, rad. Ours: measured on the stairs, the
    # front HFE reached its 1.22 rad limit in stance with the trunk 0.26 rad nose-up; with 0.1
    # the plan-only stepping stones (seed 1) stuck at x 1.88 before the goal platform.
    hfe_margin: 0.05
    # The swing leg's HFE along its path (mid-swing and 70 % of the swing, the configured step
    # height) inside HyQ's range by this much, rad. Ours: measured on the pallet, a hind leg
    # swinging down the far edge reached −1.22 rad, lagged its reference and landed on the edge;
    # 0.1 here also changed the flat-ground gait (swings reach ±1.0–1.1 rad there).
    swing_hfe_margin: 0.0
  shin_constraint:          # ours: HyQ's hind knees point forward, its front knees backward; a
    # hind foot before a step up (a front foot after a step down) puts its shin on the edge.
    # Two checks, each shortfall a terrain-boundary violation:
    # (1) at touch-down, the terrain within `length` on the shin's side of the foothold rises at
    #     most `step` above it (measured in closed loop: rh_shin on the pallet and stair edges
    #     with the feet 9–10 cm before them; rf_shin on the pallet's far edge 12 cm behind);
    length: 0.15            # m
    step: 0.06              # m
    # (2) at every phase end, every foot's shin, sampled at `samples` points from the foot to
    #     its knee, stays `clearance` above the terrain: vertically over the foot's own ground,
    #     across the shin over a raised edge. The knee comes from the predicted trunk pose (the
    #     hips follow its pitch and height; PreviewParams::knee, tested against leg IK/FK).
    #     Measured: rh_shin on the pallet edge with the foot 0.2–0.3 m behind it; lh_shin on
    #     the stairs' risers with the trunk pitched 0.18–0.34 rad, the edges between 3 samples.
    clearance: 0.03         # m: the shin capsule's radius (0.02) plus a centimetre
    samples: 4              # ours: 6 cm apart along a 45° shin (an edge between two: to 1.5 cm)

solver:
  # CMA-ES (optim::CmaEs, box bounds, linear scaling of each box to [0, 10] as the authors'
  # linScalingStrategy). The authors ran λ = 1850, σ = 0.85, no iteration limit: 10–15 min per
  # course (paper Sec. VI-A). Ours: a small λ and a generation cap, warm-started from the
  # previous cycle, so one cycle takes a few ms (bench/coupled_bench.cc).
  # λ of the warm and forward runs, and λ0 of the cold retries (IPOP doubles it per restart).
  # Ours (Hansen's default for n = 26 is 13): a warm run refines from a learned covariance
  # (carry_covariance below) and needs few samples; a retry searches the whole box (σ 3.0) and
  # wants more. Measured with carry_covariance, plan-only over flat, pallet, gap25, stepping_stones
  # and stairs × seeds 1-3 (`quadstep plan --planner coupled --terrain NAME --set
  # coupled.solver.seed=N`), and closed loop with `quadstep bench --seeds 1,2,3,4,5` (exact) and
  # `--map sensed` (gap25 and the stones, the marginal sensed courses). With the map's
  # drop.lowest_voxel rule (config/mapping.yaml), seeds 1-5 sensed:
  #   24 / 48 and a 300-generation retry cap (below): 15 of 15 goals; exact 25 of 25 (highest
  #     touch-down 0.41); sensed 10 of 10 (highest 0.74), flat, pallet, stairs 9 of 9 (seeds 1-3);
  #   24 / 64 and the 400 cap: 15 of 15, 819-1046 k evaluations on the stones against 567-685 k;
  #     exact 25 of 25 (0.55); sensed 10 of 10 (0.69), flat, pallet, stairs 9 of 9;
  #   24 / 24 and the 400 cap: sensed 8 of 10 (gap25 held at seed 5, a 1.0 touch-down on the
  #     stones at seed 5).
  # Before that rule, seeds 1-3 sensed: 24 / 64 5 of 6; 24 / 24 fails both at seed 1; 32 / 32 3
  # of 6 (gap25 0 of 3); 64 / 64 5 of 6, and 24 of 25 exact (a 1.0 touch-down on the pallet);
  # 24 / 48 with the 300 cap 3 of 6; 16 / 16 reached 11 of 15 plan-only goals. Without
  # carry_covariance, 64 / 64 (the former setting) took 0.84-4.6 s a course plan-only.
  lambda: 24
  lambda_retry: 48
  # Parents μ = ⌊λ·parent_fraction⌋ of every run (optim::CmaEsOptions::parent_fraction; Hansen's
  # default 0.5). Ours: 0.34, μ 8 of λ 24 and 16 of 48. Branch and bound (bound_evaluations below)
  # completes only the μ best candidates of a generation, so fewer parents evaluate fewer in full.
  # Plan-only, 5 courses × seeds 1-9, one thread (`quadstep plan --planner coupled --terrain NAME
  # --set coupled.solver.seed=N --set coupled.solver.threads=1`): 0.5 → 0.34 took the completed
  # candidates from 6.35 M to 4.45 M (all candidates 11.89 M → 11.91 M, every goal reached), the
  # summed time from 28.6-28.9 s to 24.0 s; on two threads, interleaved, 29.2 → 26.2 s (stairs
  # 9.04 → 8.54, stones 7.22 → 6.10, gap25 4.98 → 4.12). Closed loop: exact 25 of 25 (`quadstep
  # bench --seeds 1,2,3,4,5`, highest touch-down 0.67), sensed seeds 1-3 15 of 15, sensed seeds
  # 1-60 gap25 59 of 60 (59 at 0.5), the stones 52 of 60 (55), sensed seeds 1-30 the stairs 30 of
  # 30 (28), the pallet 30 of 30 (30). Not kept: 0.25 (μ 6 of 24; 23.3 s on one thread, but the
  # exact stairs fell at seed 5, sensed gap25 54 of 60, the stones 48 of 60, the stairs 29 of 30);
  # 0.34 with min_eigen_gap 12 (fewer candidates, 11.71 M, but sensed gap25 58, the stones 52, the
  # stairs 28, and seeds 1-3 14 of 15); 0.34 with λ 20, 28 (μ 6, 9), or max_generations 110
  # (plan-only 11.40 M, 13.32 M, 11.95 M candidates; not run closed loop). 0.2 and 0.17 (μ 4 of 24)
  # took more candidates (13.67 M, 13.90 M).
  parent_fraction: 0.34
  sigma_warm: 0.3           # ours: 10 % of each box around the previous solution
  sigma_cold: 3.0           # ours: the retry when the warm run ends infeasible
  # ours (warm and forward runs: 120 × λ 24 = 2880 evaluations; 80 made the stones slower,
  # 2.0-2.6 s, through more retries)
  max_generations: 120
  # ours (retry, over its IPOP restarts). Retries that end feasible are so by generation 150-350
  # (stepping stones, gap25: none later in 43 traced, at λ 64 from the identity); with the
  # stagnation stop below, 1000 → 400; with λ_retry 48, 300 (measured above; 200 at λ 64 made
  # plan-only gap25 slower at seed 1, 570 k evaluations against 488 k).
  max_generations_retry: 300
  retry_restarts: 4         # ours: IPOP restarts of the retry (the authors' max_restarts 10)
  seed: 1
  # Generations between eigendecompositions of C (optim::CmaEsOptions::min_eigen_gap; 0 =
  # Hansen's lazy rule, every generation at n = 26, λ = 24). Ours: one decomposition costs far
  # more than a generation's 24 cost evaluations (~1 µs each); 8 takes the flat-ground cycle
  # median from 19 to 7 ms with the same feasibility (tests/planners/coupled_planner_test.cc).
  min_eigen_gap: 8
  # Threads evaluating a generation's λ candidates, 1 or 2 (ours: the machine's two cores; the
  # caller and a worker thread claim the candidates one by one, the costs are the same as
  # serially, so plans do not depend on it: tests/planners/coupled_planner_test.cc). When the
  # worker loses its core to another process, the next 50 generations run serially
  # (PreviewProblem::Worker::kStall): with a CPU hog beside it, plan-only gap25 took 5.8-6.9 s
  # on two threads, 5.8-7.6 s on one, and 12.7-13.5 s with the former fixed halves.
  threads: 2
  # TolFun (optim::CmaEsOptions::f_tolerance): a run stops when the best cost over the last
  # 10 + 30n/λ generations and the current generation's costs both span less than this. Ours.
  f_tolerance: 1.0e-9
  # Good enough (optim::CmaEsOptions::stagnation_*, ours): a run stops once its best cost is
  # below the smallest soft-constraint offset (feasible) and improved by at most
  # stagnation_tolerance (relative) over the last stagnation_generations (0 = off). The retries
  # ran their 1000 generations to the cap (feasible after 150-350, then 2-5 → ~1 cost units).
  # Plan-only over the 5 courses × 3 seeds, CMA-ES evaluations 26.6 M → 15.7 M at 30 / 1 % and
  # the 400 cap, 15 of 15 goals, closed loop (tests/eval) 12 of 12 over seeds 1-3 (before: 10).
  # At 30 / 1 % nearly every retry still ends on the 400 cap (the stop fires in a few forward
  # retries): the cap does most of it. 20 / 5 % (14.9 M with the 1000 cap) and 10 / 10 %
  # (15.3 M) also kept the 15 plan-only goals but lost the closed-loop pallet at seed 1 (a hind
  # shin on the pallet edge). The warm run with 20 / 1 % missed a goal (stairs seed 3).
  stagnation_generations: 0
  stagnation_generations_retry: 30
  stagnation_tolerance: 1.0e-2
  # The forward run (CoupledPlanner::optimize, ours) replaces the warm solution when its new
  # footholds advance further by forward_margin in total, m; it is skipped when the warm solution
  # is feasible and already advances forward_skip_lead beyond the forward seed, m. Measured with
  # distance_gain 30 at seed 1: 55 of 129 forward runs on the stairs, stones and gap25 met this,
  # and none of their solutions was taken. Plan only, seeds 1-3: the stones 567-685 k
  # evaluations → 388-499 k, stairs 478-541 k → 440-541 k, gap25 279-397 k → 296-336 k.
  # Closed loop: exact 25 of 25 (`quadstep bench --seeds 1,2,3,4,5`, highest touch-down 0.48);
  # sensed seeds 1-30, gap25 28 of 30 with it and without, the stones 28 of 30 (27 without).
  forward_margin: 0.05
  forward_skip_lead: 0.05
  # A cold retry stops at its first feasible sample, and a warm run (sigma_warm, this cycle's
  # warm-run shape, max_generations) polishes from there (ours, CoupledPlanner::retry). A retry
  # from σ 3.0 needs 100-290 generations to its first feasible sample (stones, seed 1) and
  # spends the rest of its 300 on costs ~15 → ~3. Measured plan only, seeds 1-3: with
  # distance_gain 30 it takes the stairs from 460-547 k evaluations to 402-510 k, gap25 from
  # 184-213 k to 150-174 k; at distance_gain 1 gap25 seed 1 took 613 k against 316 k without
  # it (the polished solutions lead into more retries). Off until distance_gain is raised.
  retry_polish: false
  # Repair before a retry (ours, CoupledPlanner::retry): the infeasible solution's touch-downs
  # above half the terrain threshold, or failing the touch-down shin check (shin_constraint.step),
  # move to the nearest cell of their foothold region that is cheap, with its 2 cm neighbours (as
  # the warm start's terrain seeds), and clear of that check; a warm run, on a random stream of its
  # own, starts there, and the cold search runs only if that ends infeasible. Plan-only, 5 courses
  # × seeds 1-9 (`quadstep plan --planner coupled --terrain NAME --set coupled.solver.seed=N`):
  # 14.34 M → 11.91 M evaluations, every goal reached; the stones 4.29 → 2.96 M (retries 2.45 →
  # 0.97 M; 144 of 168 repairs feasible), gap25 2.55 → 2.06 M (51 of 71), stairs 4.30 → 3.78 M
  # (retries 0.93 → 0.35 M; 33 of 43). Closed loop: exact 25 of 25 (`quadstep bench --seeds
  # 1,2,3,4,5`, highest touch-down 0.78); sensed seeds 1-3 15 of 15; sensed seeds 1-60 gap25 59
  # of 60 (54 without), the stones 55 of 60 (55): four of the five failures reach the goal with a
  # front foot in the goal platform's far edge band (x 2.45-2.46; its cheap part is 7 cm shorter
  # than the stance), as the failures without it; sensed seeds 1-30 the pallet 30 of 30, the
  # stairs 28 of 30 (30 without; a right foot 5-6 cm from the staircase's side edge). Not kept:
  # the repair without the shin check (the stairs 4.26 M, sensed 27 of 30); the repair on the
  # warm run's random stream (12.25 M; a failed repair then reshuffled the rest of the course:
  # the stairs 4.40 M, sensed stones 24 of 30 at seeds 1-30); a target 4 cm inside the cheap cells
  # (13.14 M, fewer repairs feasible).
  # repair_extent: the searched box around the region's centre, in foothold regions. 1.5 (a
  # whole region can lie in the gap) took 11.70 M plan-only (gap25 1.66 M, 64 of 67 repairs
  # feasible) but lost runs on the sensed stones: 52 of 60, the `make test` seed 1 among them
  # (a touch-down at exact cost 0.87 on the goal platform's far edge); gap25 59 of 60.
  retry_repair: true
  repair_extent: 1.0
  # Warm start with a learned covariance shape (ours, CoupledPlanner::optimize): the warm run
  # samples from the previous cycle's warm-run covariance (trace-normalized; the committed slots'
  # rows and columns reset to the identity, they now stand for new phases), the forward run from
  # this cycle's. The receding horizon re-solves nearly the same problem every phase, and C holds
  # its couplings (a CoP shift against a duration, a foothold against the CoM travel). Measured
  # plan-only at λ 64, seeds 1-3: the stones 4.0-4.6 → 2.2-2.7 s (forward retries 563-677 k →
  # 128-179 k evaluations), gap25 1.5-2.0 → 1.1-1.3 s, stairs 3.3-3.9 → 2.5-2.6 s; with the warm
  # run alone carrying it (the forward run from the identity), the stones still took 3.7-4.0 s.
  # It also lets λ fall from 64 to 24 (above).
  carry_covariance: true
  # Branch and bound over each generation (ours; PreviewProblem::bound_batch/complete_batch with
  # optim::CmaEsOptions::branch_and_bound): every candidate first gets a lower bound of its cost
  # from the rollout alone (CoP, model, MCoT, velocity, foothold costs, reach box), and is
  # completed (trunk poses, HFE ranges, shin keep-out, distance to a cheap cell) in the order of
  # that bound only while it can still be among the generation's μ best. CMA-ES reads only those;
  # its boundary weights take the IQR of the bounds for that of the costs (their ratio: median
  # 1.00, 10-90 % 0.89-1.02 on the stairs, stones and gap25, plan only, seed 1).
  bound_evaluations: true

horizon:
  # Commanded speed along the course, m/s: the task (10 cm/s); the paper's Table II speeds
  # are 9–13 cm/s.
  speed: 0.1
  # The command is (goal − CoM)/approach_time capped at `speed`, so the robot slows down at the
  # goal, s. Ours (about one cycle).
  approach_time: 2.0
  # Stop when the predicted CoM is this close to the goal, or to the goal line across the course
  # (the CoM sways sideways while crawling), m. Ours (task: 5–10 cm).
  goal_tolerance: 0.05
  # Final four-foot phase: the CoM to rest at the goal, s. Ours.
  stop_duration: 1.5
  # After an infeasible cycle: a four-foot phase to rest, then replan from rest, s. Ours.
  hold_duration: 0.8
  max_holds: 3              # ours: consecutive holds before the planner gives up
  max_course_time: 150.0    # ours: planned seconds before it gives up
  # Launch from rest, s. Ours: from rest a linear CoP (2) cannot reach the next support triangle
  # and keep the cart-table bounded in one phase; a four-foot phase whose CoP steps back and then
  # moves to the shared region of the next triangles (the scripted crawl's start) does.
  launch_duration: 1.0
  # Command feedback (ours): at cruise the speed handed to the velocity cost (10) is `speed` times
  # the ratio of the planner's command to the CoM's committed speed over the last committed cycle
  # (6 phases), within ±this fraction of `speed`; 0 = off. A one-cycle receding horizon commits
  # only the first phase of each plan, so the executed speed is not the planned average. Flat
  # ground, steady speed for 0.1 m/s as `quadstep plan --planner coupled --terrain flat --set
  # coupled.solver.seed=N` prints it: without the feedback 0.104, 0.131, 0.088, 0.117 m/s at seeds
  # 1-4; with ±0.3, 0.097-0.107 m/s at seeds 1-8 (tests/planners/coupled_planner_test.cc).
  max_speed_correction: 0.3
  # Phases committed per optimization: paper Sec. IV-B1 / authors num_controls_ = 1.
  commit_phases: 1
