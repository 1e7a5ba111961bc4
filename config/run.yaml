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
