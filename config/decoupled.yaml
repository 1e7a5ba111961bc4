# Decoupled motion and foothold planner (paper Sec. II-A, its refs [1, 2]; Sec. VI-A, Table II;
# planners/decoupled/decoupled_planner.h): ARA* body path on a (x, y, yaw) lattice, greedy
# footholds along it, a fifth-order CoM per phase with the cart-table CoP (2)-(3) in the support
# polygon. Sources: "paper" = the paper's section/equation; "authors" = their dwl/terrain-server
# code and configs (reference/decoupled-planner.md, reference/hyq-and-authors-parameters.md §2.2);
# "xpp" = Winkler's ZMP optimizer (ibid. §3); "ours" = chosen here, with the reason. Units SI.
# Measurements: docs/decoupled-planner.md.

lattice:
  # State resolution x, y (m) and yaw (rad): authors' SpaceDiscretization(0.04, 0.04, π/200).
  resolution_xy: 0.04
  resolution_yaw: 0.015707963267948967
  # Motion primitives (dx, dy, dyaw) in the body frame, each group with its cost (dimensionless,
  # the authors' unit: a 20 cm step = 0.5): authors' body_motor_primitives.yaml.
  primitives:
    forward:                # ±dx (backward included), cost 0.5
      cost: 0.5
      steps: [0.04, 0.08, 0.12, 0.16, 0.20]
    lateral:                # ±dy, cost 1.0
      cost: 1.0
      steps: [0.04, 0.08, 0.12, 0.16]
    arcs:                   # (dx, dy, dyaw) and its sign pattern (+,+,+) (+,−,−) (−,+,−) (−,−,+)
      cost: 0.5
      moves:
        - [0.04, 0.015, 0.3588]
        - [0.04, 0.0125, 0.3029]
        - [0.04, 0.01, 0.255]
        - [0.04, 0.0075, 0.1854]
        - [0.04, 0.005, 0.1244]
        - [0.04, 0.0025, 0.0624]
        - [0.08, 0.025, 0.3029]
        - [0.08, 0.02, 0.255]
        - [0.08, 0.015, 0.1854]
        - [0.08, 0.01, 0.1244]
        - [0.08, 0.005, 0.0624]
        - [0.12, 0.03, 0.255]
        - [0.12, 0.0225, 0.1854]
        - [0.12, 0.015, 0.1244]
        - [0.12, 0.0075, 0.0624]
        - [0.16, 0.03, 0.1854]
        - [0.16, 0.02, 0.1244]
        - [0.16, 0.01, 0.0624]
        - [0.20, 0.025, 0.1244]
        - [0.20, 0.0125, 0.0624]
    turns:                  # ±dyaw in place, cost 0.5
      cost: 0.5
      steps: [0.04, 0.08, 0.12, 0.16, 0.24, 0.28]

edge_cost:
  # Nominal stance foot |x|, |y| from the body pose (base frame), m: authors' properties.yaml
  # (±0.36, ±0.32, −0.55).
  nominal_stance: [0.36, 0.32]
  # Foothold search window around each stance foot, m: x [min, max] (mirrored for a backward
  # action: symmetric here); y [inward, outward] (left legs; right legs mirrored). Authors:
  # x ±0.225, y −0.085 … 0.15 (a 0.45 × 0.235 m window).
  window_x: [-0.225, 0.225]
  window_y: [-0.085, 0.15]
  window_resolution: 0.04   # m, authors
  # A leg window's cost is computed once per foot cell (window_resolution) and yaw bucket (rad)
  # and shared by every state that puts a foot there. Ours: 0.05 rad turns a window's far corner
  # by < 7 mm, a sixth of its resolution.
  window_yaw_bucket: 0.05
  cheapest: 10              # mean of the k cheapest window cells per leg: authors' number_top_cost
  # Cost of an unknown cell (TerrainModel::known false), in terrain-cost units [0, 1]. Authors:
  # 1.15 × the map's mean cost (0.02-0.1 on these courses: nearly the free-space assumption of
  # planning in unknown terrain); ours a constant of that size, independent of the search order
  # and of how much has been mapped: 0.1, a little dearer than cheap known ground (flat ≈ 0), so a
  # path runs on into the unmapped part ahead and is replanned there. Measured on the sensed map
  # (docs/decoupled-planner.md), seeds 1-4, crossed with 0.1 / 0.5: stepping stones 1 / 1, pallet
  # 4 / 3, ramp15 0 / 1, ramp20 0 / 0 of 4 (no clear difference; 0.5 also pulled the first pose
  # 25 cm sideways towards seen ground on the pallet, a hind foot's region then unseen).
  unknown_cost: 0.1
  terrain_weight: 1.0       # weight of the mean window cost; authors (sum of features) 1
  # Added per leg whose window has no cell that is unknown or below footholds.terrain_threshold
  # (ours; every cell known and forbidden: an unknown cell may still hold a foothold, and counting
  # it as none put the penalty on every leg beyond the sensor's reach, so the search on the
  # sensed stepping stones ran out of its budget without a path): the
  # mean of the k cheapest cells is at most 1 per leg, so a leg with no foothold at all cost a
  # quarter of a step and the path on the stairs ran beside them with a leg off the terrain
  # (measured). 10 = twenty 20 cm steps: avoided where any way round exists; where none does the
  # path still leads to the obstacle, and the foothold stage stops there with its reason.
  no_foothold_cost: 10.0
  # Potential leg collision (authors' PotentialLegCollision): in the leg workspace (±x, ±y, m, at
  # the resolution) around each stance foot, the (max − mean) height mapped linearly from
  # [clearance, collision] to [0, 1], averaged over the legs. Authors: clearance 0.04, collision
  # 0.2, workspace ±0.15 × ±0.125 at 0.04.
  leg_collision:
    weight: 2.0             # ours: authors 50-500 in their reward form (min reward −2, log
                            # barrier); here a linear [0, 1] cost, 2 = a fully blocked leg costs
                            # as much as two forbidden windows. Not tuned per course.
    clearance: 0.04
    collision: 0.2
    workspace: [0.15, 0.125]
    resolution: 0.04
  # Body orientation (authors' PotentialBodyOrientation): plane through the four legs' cheapest
  # window cells, its larger roll/pitch mapped linearly from [flat, max] to [0, 1]. Authors: flat
  # 1°, max 30°.
  orientation:
    weight: 2.0             # ours, the same scale as leg_collision (authors 50 in reward form)
    flat: 0.017453292519943295
    max: 0.5235987755982988
  # Lazily filled raster of the terrain's cost and height that the windows sample (ours: one
  # TerrainModel query per cell instead of one per window cell and state), m: the terrain's grid
  # (paper Sec. VI-A, 2 cm); margin around the start-goal box, m (outside it: direct queries).
  raster_resolution: 0.02
  raster_margin: 1.5

heuristic:
  # "admissible" (ours, kept): h = max(c_xy·d_xy, c_yaw·d_yaw, c_min·n_xy, c_min·n_yaw) with d the
  # distance to the goal region, c_xy and c_yaw the least primitive cost per metre and per radian
  # of the lattice's steps, c_min the least primitive cost and n the least number of edges that
  # can cover d (the longest lattice step and turn): never above the true cost, consistent, so
  # every ARA* iteration's ε bound holds; exact on cheap ground (flat: ε = 1 proven after 13
  # expansions).
  # "authors": h = (5‖Δxy‖ + 2.5|Δyaw|)·1.15·(mean cost + 0.1) (AdjacencyModel::heuristicCost),
  # not admissible (its bounds nominal only); the mean cost over the start-goal raster.
  kind: admissible
  authors_xy: 5.0
  authors_yaw: 2.5
  authors_uncertainty: 1.15
  authors_offset: 0.1

goal:
  # Goal region: body pose within xy_tolerance (m) of the goal point and yaw_tolerance (rad) of
  # the goal heading (the start → goal direction). Authors' goal test: 0.1 m, 0.1 rad.
  xy_tolerance: 0.1
  yaw_tolerance: 0.1

search:
  # ARA* ε schedule: initial 5 (SBPL's default; the authors' node 3 — measured here, ε₀ = 3 took
  # 4379 expansions to the first solution on the stairs and 2189 on the stepping stones, ε₀ = 5
  # 24 and 13, the same path cost within 2 %: docs/decoupled-planner.md), decrement 0.5 (SBPL 0.2
  # — ours: fewer iterations to the same final bound), final 1 (SBPL).
  epsilon_initial: 5.0
  epsilon_decrement: 0.5
  epsilon_final: 1.0
  # Budgets over all iterations (the search keeps its best solution when one runs out); authors
  # 5-15 s. Ours: an expansion budget, so a plan does not depend on the machine's speed (no time
  # budget, 0); 15000 expansions ≈ 0.5 s here (bench/decoupled_bench.cc).
  max_seconds: 0.0
  max_expansions: 15000

footholds:
  # Crawl order (paper Sec. II-A, authors' locomotion pattern LF→RH→RF→LH).
  order: [lf, rh, rf, lh]
  # Foothold region around the stance foot of the body pose, m: x [min, max], y [inward, outward]
  # (left legs; right mirrored). Paper Sec. VI-A: the decoupled planner's conservative 20 × 23.5
  # cm (authors' window y −0.085 … 0.15).
  region_x: [-0.10, 0.10]
  region_y: [-0.085, 0.15]
  resolution: 0.02          # m: the terrain grid (paper Sec. VI-A)
  # Terrain threshold: no foothold on a cell whose cost is at or above it. Paper Sec. VI-A (80 % of
  # the maximum), as coupled.cost.terrain_constraint.threshold.
  terrain_threshold: 0.8
  # Nor with one of its four neighbours `margin` away at or above it, m. Ours: 0 — the cost map's
  # height-deviation window already keeps the cheap cells ~10 cm inside every edge, and the
  # stepping stones' cheap cores are 8 × 4 cm: a 2 cm margin removed every stone (measured).
  margin: 0.0
  # The terrain term of the score: the mean cost of the candidate and its eight neighbours this
  # far away (m; unknown at 1) instead of the candidate's cost alone, a soft margin (of a cheap
  # region's cells the one deepest inside it scores best). Ours: 0, the cell alone. Measured
  # (docs/decoupled-planner.md): 0.02 took the sensed stepping stones from 1 to 3 of 4 seeds, but
  # moved the feet 2 cm on the stairs and a front shin then hit a tread's edge stepping down the
  # whole stairs (exact map; with shin_clearance 0.04 that crossed, and the stairs to the top fell
  # instead): the shin checks' knee model, not this term, is what is short there.
  terrain_spread: 0.0
  # A leg whose stance foot is this close to its nominal spot at the next pose does not step
  # (authors' remove_footholds 0.06-0.10 m).
  min_step: 0.06
  # Kinematic reach: a stance foot within ±reach (x, y) of its nominal stance spot at every body
  # pose it carries (the coupled planner's reach box, coupled.cost.reach_constraint.box).
  reach: [0.30, 0.20]
  # Support triangle of the next swing (the three feet left when the next leg lifts): inradius at
  # least `unstable` (hard; the CoP margin r plus a 2 cm core, ours — the authors' 0.08 is below
  # r = 0.1) and full score from `stable` (authors 0.13-0.15).
  stable_inradius: 0.15
  unstable_inradius: 0.12
  # Score weights: terrain cost, support triangle, leg collision (max height in the leg workspace
  # above the candidate, [clearance, collision] → [0, 1]), stance posture (distance to the stance
  # spot / the region's half diagonal). Authors (pallet.yaml): 1 (terrain), 100, 5000, 1, with
  # reward-form features; ours on linear [0, 1] features: the same order.
  weight_terrain: 1.0
  weight_triangle: 1.0
  weight_leg_collision: 5.0
  weight_posture: 0.2
  leg_collision_clearance: 0.04
  leg_collision_collision: 0.2
  leg_workspace: [0.15, 0.125]
  # Touch-down shin check (planners::touchdown_shin_clear), m: coupled.cost.shin_constraint
  # length and step (tuned there on the pallet and stairs; the same robot).
  shin_length: 0.15
  shin_step: 0.06
  # The shin in stance (ours), at the body's poses at touch-down and at the leg's next lift-off:
  # the shin (foot → knee; the knee from the trunk on the support plane through the feet, the
  # preview model's (4)-(7) rule) at shin_samples points stays shin_clearance above the terrain
  # (m; coupled.cost.shin_constraint.clearance: the capsule's 2 cm radius plus 1 cm). Without it a
  # hind foot placed 15 cm before the pallet's edge (passing the touch-down check) stayed there
  # while the body moved on, and the shin hit the edge (pallet, stairs: falls).
  shin_clearance: 0.03
  shin_samples: 8
  # Fractions of the swing at which the shin of the foot coming down onto the candidate is
  # checked (the trunk between its lift-off and touch-down poses). Ours: late in the swing, where
  # the foot passes an edge it steps down from or up to.
  swing_shin_fractions: [0.7, 0.85]

com:
  # Cart-table height h (2)-(3), m: CoM above the CoP, and trunk above the support plane (xpp
  # 0.58; as coupled.preview.body_height).
  body_height: 0.58
  # Stability margin r: the support polygon shrunk by it (paper Sec. VI-A/B, r = 0.1 m; xpp 0.1 on
  # the front/hind/side edges).
  stability_margin: 0.1
  # Constraint instants per phase of the QP (xpp: every 0.1 s; ours 8 per phase), its extra margin
  # over r (m, ours), and the spacing of the dense check after each solve (s, ours): a violation
  # between instants doubles the instants of that window (up to max_samples) and re-solves.
  samples: 8
  max_samples: 32
  extra_margin: 0.003
  verify_dt: 0.002
  # Cost: ∫‖c̈‖² dt (xpp, Kalakrishnan et al.; x and y weights 1.0 and 1.5 in xpp — ours equal, the
  # course may turn) plus tracking of the body path at the constraint instants (1/m², ours: the
  # path is a guide, the CoP constraint shapes the motion).
  weight_acceleration: 1.0
  weight_tracking: 1.0
  # Tracking of the goal at the plan's last instant (1/m², ours): the path tracking above is a
  # guide, and with it alone the CoM came to rest 11-15 cm from the goal (gap25: 1.33 of 1.45 m,
  # 0.13 m to the side), short of the course's goal line; the CoP constraint still decides.
  weight_final: 1000.0
  regularization: 1.0e-9
  # Sliding window of phases per QP, and how many of them are kept before the next window (ours:
  # a dense QP of 12 variables per phase; 8 phases = 96 variables).
  window_phases: 8
  commit_phases: 4
  # On an infeasible window, its durations are stretched by this factor, up to this many times
  # (ours: the paper tuned the durations per terrain, Sec. VI-A).
  retry_stretch: 1.5
  max_retries: 2

timing:
  # Pre-configured durations, s. Paper Sec. VI-A: swing 0.5-0.7 s, stance 0.05-1.4 s (xpp example
  # swing 0.6, four-leg 0.2). Ours: 0.6 s swing; 0.35 s four-leg phase between swings (the CoP
  # crosses between triangles there); 1.0 s first four-leg phase from rest; 1.2 s final one to
  # rest.
  swing: 0.6
  four_leg: 0.35
  launch: 1.0
  stop: 1.2

trunk:
  # Swing apex above the higher end and clearance over the terrain between lift-off and
  # touch-down, m: as coupled.preview.step_height / clearance (the authors' step_height 0.1; the
  # coupled planner's 0.08 clears a 14 cm riser).
  step_height: 0.1
  clearance: 0.08

replan:
  # Replan when a touch-down lands farther than this from its planned foothold, m (ours: twice
  # the foothold margin above), or when a planned foothold's cost rises to the terrain threshold
  # in the map.
  foothold_error: 0.04
  # A plan that stops short of the goal (its footholds ran into ground the sensed map has not
  # seen) is extended from the map as it has grown once only this many of its swings are left
  # (ours: one crawl cycle). Replanning at every map change instead made a new body path every
  # phase on the sensed stepping stones, and the robot stepped about its start for 30 s.
  frontier_steps: 4
