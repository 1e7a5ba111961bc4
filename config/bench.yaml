# `quadstep bench` (src/apps/commands.cc, eval::run_course): the closed-loop suite of the coupled
# planner and the whole-body controller, every course at every solver seed, with the bar of
# tests/eval/coupled_closed_loop_test.cc. The closed-loop tests run solver seeds 1-3 per course;
# the suite is the long run over more seeds that does not belong in `make test` (2-5 s per run).

# Seeds of every course: each goes to the parameters that draw random numbers (config/report.yaml
# seed_keys: the CMA-ES seed of the coupled planner, the depth noise of the sensed map; a planner
# and map with none run once). Ours: the seeds the closing notes report.
seeds: [1, 2, 3]
# Bar: the CoM within this of the goal line at the end, m (ours, the tests' bar). The rest of the
# bar (no fall, planner at its goal, touch-downs below 0.8, no WBC failure): README "Results".
goal_margin: 0.1
# Courses: a built-in terrain (or a YAML file), the goal x, m (default: the terrain's), and the
# simulated time allowed, s (default: the walking time rule of config/run.yaml, as `quadstep run`:
# time_base + time_per_metre × the course length; the coupled planner's 40-45 s fixed before would
# cut the decoupled planner's slower crawl, 5 cm/s, short of the goal). Ours: the closed-loop
# tests' courses.
courses:
  - {terrain: flat}
  - {terrain: gap25}
  - {terrain: stepping_stones}
  - {terrain: pallet}
  - {terrain: stairs, goal: 2.24}  # to the middle of the 0.42 m top (x 1.76-2.72)
# Solver seeds of `quadstep bench --family` (each instance is a new terrain, so one seed per
# instance measures the rate over terrains). Ours: issue 22's measurement (instances 1..10, seed 1).
family_seeds: [1]
# Push campaigns (issue 26 item 5; `bench --pushes N --push-force F` set count and force): each run
# gets `count` pushes on the trunk, `force` N for `duration` s, in a horizontal direction drawn
# uniformly, at times drawn uniformly in [start, start + per_metre × the course's start-to-goal
# length] (the walking part: the robot walks at ~0.15-0.2 m/s, 5-7 s/m; 8 s/m at the 0.1 m/s
# before issue 27), at least `spacing` s apart; the
# draw is seeded by the run's seed and the course (the same pushes for every planner). Ours: the
# issue's 200 N for 0.2 s (0 pushes: the suite as it is); start after the 1 s standing scan and the
# launch.
pushes:
  count: 0
  force: 200.0
  duration: 0.2
  start: 5.0
  per_metre: 5.0
  spacing: 2.0
