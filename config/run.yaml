# `quadstep run` and `quadstep demo` (src/apps/commands.cc): what a run does when no option says.
# The default run walks the course: WBC, the coupled planner, the sensed map, to the terrain's goal.
# Time limit of a walking run without --duration: time_base + time_per_metre × the course length
# (start to goal), s. Ours: 15 s/m is 6.7 cm/s, below the 7-9 cm/s the planner averages on the
# obstacle courses (docs/coupled-planner.md), and 20 s for the start scan, launch, holds and stop.
time_base: 20.0
time_per_metre: 15.0
# Simulated time of a run that does not walk (--planner none), s.
stand_duration: 5.0
# A progress line every this many simulated seconds, s.
progress_period: 5.0
# `quadstep demo`: the terrain it crosses on the sensed map, and a rendered frame every this many
# simulated seconds (under a display, e.g. xvfb-run; skipped with a message without one).
demo_terrain: stepping_stones
demo_frame_period: 2.0
# `quadstep run --video FILE.mp4` (eval::RunVideo, sim::VideoWriter): rendered offscreen under a
# display (xvfb-run), encoded by ffmpeg. fps: issue 24 ("30 fps of simulated time"). width,
# height: the model's offscreen buffer (models/hyq/hyq.xml <global offwidth offheight>), the
# largest picture it renders; even numbers (yuv420p). crf 23: libx264's default quality; preset
# veryfast: ours, encoding keeps up with rendering. The marks (ours): a sphere of foothold_radius
# (the foot's is 2.2 cm: larger, so it shows around the foot) at each planned foothold, and the
# CoM's path as thin boxes of path_width half-width, a point every path_step of travel.
video:
  fps: 30.0
  width: 1280
  height: 720
  crf: 23
  preset: veryfast
  foothold_radius: 0.03
  foothold_rgba: [0.2, 0.9, 0.3, 0.8]
  path_width: 0.008
  path_step: 0.01
  path_rgba: [1.0, 0.55, 0.1, 1.0]
# Bounds on what a user can type or give in a file (docs/hardening.md), so that no input asks for
# unbounded memory or time: a value outside is an input error (exit 2) before anything runs.
limits:
  # --duration and map --scan-time, s of simulated time. Ours: 6x the longest default time limit
  # of a built-in course (the mixed course: 20 + 15 x 4.3 m = 85 s); a run keeps ~60 kB of
  # log.csv per simulated second (the demo: 1.56 MB for 26 s), so 36 MB at the bound, and a run
  # at a real-time factor near 1 then takes 10 minutes.
  max_duration: 600.0
  # --frames, the shortest period between two rendered frames, s. Ours: run.video.fps (30 fps),
  # a frame per video frame; every PNG is ~1 MB, so 600 s at this period is 18,000 files.
  min_frame_period: 0.033
  # --wbc-rate, Hz. The top: the physics rate (1 kHz, models/hyq/hyq.xml timestep 0.001), the
  # controller cannot run more often than the physics steps. The bottom (ours): 10 Hz, a tenth of
  # the log rate; below it a 600 s run still ends, and nothing stands at a slower rate.
  min_wbc_rate: 10.0
  max_wbc_rate: 1000.0
  # --push, the largest force a push may give, N. Ours: 12x HyQ's weight (85 kg x 9.81 = 834 N);
  # issue 26 asks for 200-300 N pushes, and the bound only keeps the physics finite.
  max_push_force: 10000.0
  # --seeds of bench/report and --instances of bench/map --family: how many of them one command
  # may name, and the largest seed. Ours: 1000 runs per course is ~1 h of a 2-5 s run on every
  # core; the report's default is 20 seeds (config/report.yaml), the tests use 1-10.
  max_seeds: 1000
  max_seed: 1000000
  # --jobs: processes at once. Ours: more than any machine this runs on has cores (each worker
  # holds a MuJoCo model and a map, ~100 MB).
  max_jobs: 256
  # map --approach: --speed of the scripted approach, m/s, and map --reach, m. Ours: the slowest
  # speed crosses the longest built-in course (6 m) in 10 minutes of simulated time; the fastest
  # is 12x the default 0.08 m/s; a reach of 10 m is 6x the depth sensor's range
  # (config/mapping.yaml sensor.max_range 1.5 m), no cell beyond it is ever seen.
  min_approach_speed: 0.01
  max_approach_speed: 1.0
  max_reach: 10.0
  # Terrain and family files (src/terrain): the largest file read, bytes. Ours: 3,600x the
  # largest shipped terrain file (2.3 kB); a 500 x 500 height field written out with 8 digits per
  # sample fits. `--terrain /dev/zero` or a 100 MB file is rejected without reading further.
  file_bytes: 8388608
  # Every coordinate a terrain gives (centres, ramp starts, start, goal, heights), |value| <= this,
  # m, and the extent of one element (box side, ramp length or width, thickness), m. Ours: 15x the
  # longest built-in terrain (the mixed course, 6 m); a 1e12 m ramp is an input error, not a cost
  # grid the memory cannot hold.
  coordinate: 100.0
  element_size: 100.0
  # The terrain's plan-view bounding box, m². Ours: the exact costmap is a 2 cm grid over it
  # (src/terrain/terrain_spec.cc, two floats a cell), so 1000 m² is 2.5 million cells, 20 MB;
  # the largest built-in terrain covers 6 x 2.5 = 15 m².
  plan_area: 1000.0
  # Samples of one height field (rows x cols). The bound terrain_spec.cc had (2000 x 2000,
  # 32 MB of heights); a file within file_bytes holds fewer.
  heightfield_samples: 4000000
