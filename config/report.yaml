# `quadstep report` (src/apps/cmd_report.cc, src/eval/report*.cc): the paper's courses walked by
# each planner on each map at each solver seed, and the report built from the runs (report.md,
# report/index.html). docs/report.md tells how to read it and how to run it on a cluster.

# Planners of a report without --planner. Ours: both, side by side, since the decoupled planner's
# closed loop runs through eval::run_course (main 144b259); with the coupled planner alone the report
# says so (issue 24 item 6).
planners: [coupled, decoupled]
# Maps of the default `--map`. Ours: both, as the issue asks (exact = ground truth, sensed = the
# terrain map built from the depth sensor while walking).
maps: [exact, sensed]
# Solver seeds of the default `--seeds` (coupled.solver.seed). Ours: the issue's 20 seeds.
seeds: "1..20"
# What a run's seed is written to: the parameters that draw random numbers, per planner and per
# map. A planner and map with none (the decoupled planner on the exact terrain: ARA*, the CoM QP
# and the physics are deterministic) run the first seed only: more seeds would repeat one run and
# fake a rate. Ours: the CMA-ES seed (config/coupled.yaml solver.seed) and the depth noise seed
# (config/mapping.yaml sensor.seed), so each seed of the sensed map is a new noise draw too.
seed_keys:
  planner: {coupled: [coupled.solver.seed], decoupled: []}
  map: {exact: [], sensed: [mapping.sensor.seed]}
# The CoM path kept in each run's record, one point every this many simulated seconds, s. Ours:
# 10 Hz draws a smooth path at the top view's 2 cm cells and keeps bench.json small.
path_period: 0.1
# Robot poses kept per run for the keyframe strip (evenly spread from start to end), and the size
# of each rendered keyframe, px. Ours: five frames show launch, obstacles and stop.
keyframes: 5
keyframe_size: [480, 270]

# The courses: a unique name, the terrain (terrains/NAME.yaml), its Table II row in
# config/paper_table2.yaml (none: the paper has no figures for it), the source of the geometry,
# and the simulated time allowed: without `duration`, the walking time rule of `quadstep run`
# (run.time_base + run.time_per_metre × start-to-goal, config/run.yaml) to the terrain's own goal.
courses:
  - name: flat
    terrain: flat
    source: reference/terrains.md §2 (terrain-server flat_terrain.launch, IJRR commit ae13f70)
  - name: gap
    terrain: gap25
    paper: gap
    source: >-
      Table II "Gap" = the IJRR gap25 (reference/terrains.md §3, §10: the paper's Fig. 12 gap of
      25 cm); goal the far platform's centre
  - name: stepping_stones
    terrain: stepping_stones
    paper: stepping_stones
    source: >-
      Table II "S. Stones", Fig. 9c: the seven 22 cm stones of terrain-server
      stepping_stones.launch (reference/terrains.md §7); goal the far platform's centre
  - name: pallet
    terrain: pallet
    paper: pallet
    source: >-
      Table II "Pallet": terrain-server pallet.launch, one 1.2 x 2.0 x 0.14 m pallet
      (reference/terrains.md §5); goal past the pallet
  - name: stairs
    terrain: stairs
    paper: stairs
    source: >-
      Table II "Stairs", Fig. 10 "climbing up and down": terrain-server long_stairs.launch, two
      14 cm steps up, a 0.42 m top, two steps down (reference/terrains.md §4b, §10); to the
      terrain's goal past the last riser (bench.yaml's stairs stops on the top)
  - name: course
    terrain: course
    source: >-
      paper Fig. 13/14: a 10 degree ramp, a 15 cm gap, a 15 cm step (lengths ours,
      terrains/course.yaml)
  - name: ramp10
    terrain: ramp10
    source: paper Sec. VI-D "ramps up to 20 degrees" (lengths ours, terrains/ramp10.yaml)
  - name: ramp15
    terrain: ramp15
    source: paper Sec. VI-D "ramps up to 20 degrees" (lengths ours, terrains/ramp15.yaml)
  - name: ramp20
    terrain: ramp20
    source: paper Sec. VI-D "ramps up to 20 degrees" (lengths ours, terrains/ramp20.yaml)

# The Table II comparison's columns: the figure's key in a run record (bench.json; a key of the
# run's metrics.json is found inside "metrics"), its label, the factor from the record's SI unit to
# the shown one, decimals, and the column of config/paper_table2.yaml beside it. Ours: Table II's
# three columns and the foothold error of Sec. VI-A.
table2:
  - {key: footholds, label: "footholds", scale: 1, decimals: 0, paper: footholds}
  - {key: walking_speed, label: "speed [cm/s]", scale: 100, decimals: 2, paper: speed_cm_s}
  - {key: mcot_per_speed, label: "MCoT/speed [s/cm]", scale: 1, decimals: 2, paper: mcot_per_speed_s_cm}
  - {key: foothold_error_median, label: "foothold error [cm]", scale: 100, decimals: 2, paper: foothold_error_cm}
# The detailed table: every figure a run has (the metrics of issue 24 item 1 and bench's).
figures:
  - {key: paper_success, label: "paper success", scale: 1, decimals: 2}
  - {key: footholds, label: "footholds", scale: 1, decimals: 0}
  - {key: footholds_per_metre, label: "footholds/m", scale: 1, decimals: 1}
  - {key: walking_speed, label: "walking speed [cm/s]", scale: 100, decimals: 2}
  - {key: average_speed_mps, label: "whole-run speed [cm/s]", scale: 100, decimals: 2}
  - {key: mcot, label: "MCoT", scale: 1, decimals: 3}
  - {key: mcot_positive, label: "MCoT (positive work)", scale: 1, decimals: 3}
  - {key: mcot_planner, label: "MCoT, planner's (11)", scale: 1, decimals: 3}
  - {key: mcot_per_speed, label: "MCoT/speed [s/cm]", scale: 1, decimals: 3}
  - {key: foothold_error_median, label: "foothold error median [cm]", scale: 100, decimals: 2}
  - {key: foothold_error_max, label: "foothold error max [cm]", scale: 100, decimals: 2}
  - {key: max_touchdown_cost, label: "highest touch-down cost", scale: 1, decimals: 2}
  - {key: plan_median_ms, label: "planning median [ms]", scale: 1, decimals: 0}
  - {key: plan_max_ms, label: "planning max [ms]", scale: 1, decimals: 0}
# Box plots over the seeds, per course, a box per planner and map.
box_plots:
  - {key: walking_speed, label: "walking speed [cm/s]", scale: 100}
  - {key: average_speed_mps, label: "whole-run speed [cm/s]", scale: 100}
  - {key: footholds, label: "footholds", scale: 1}
  - {key: mcot, label: "MCoT", scale: 1}
  - {key: plan_median_ms, label: "planning per cycle, median [ms]", scale: 1}
