# Terrain mapping (paper Sec. III): depth sensor, OctoMap occupancy map, terrain costmap.
# Each value names its source: "paper" (the T-RO paper), "authors" (their terrain-server /
# octomap_server configs, reference/hyq-and-authors-parameters.md §2.1), or "ours" with the reason.

sensor:
  # Front face of HyQ's trunk box (half length 0.5 m, models/hyq/hyq.xml), 5 cm up: paper Fig. 2
  # (an RGB-D camera on a pan/tilt unit at the front of the robot); exact numbers ours.
  mount_position: [0.5, 0.0, 0.05]
  # Centre tilt below the horizon [deg]. Ours: with the 45° vertical FOV and the tilt sweep it
  # covers from about 0.1 m to 1.4 m ahead of the sensor at HyQ's 0.6 m stance height.
  tilt_deg: 55.0
  # Asus Xtion field of view (the paper's sensor, Fig. 2): 58° × 45°.
  fov_horizontal_deg: 58.0
  fov_vertical_deg: 45.0
  # Rays per scan: 160 × 120 = 19200 (the Xtion's QQVGA mode; ours, sized to the 50 ms budget:
  # bench/mapping_bench.cc).
  width: 160
  height: 120
  # Range [m]: max 1.5 from the authors' octomap_server launch (sensor max_range 1.5); min ours
  # (the simulated sensor has no 0.8 m Xtion blind zone, and the ground 0.2 m ahead matters).
  min_range: 0.2
  max_range: 1.5
  # Scan rate [Hz]. Ours: the paper needed >= 2 Hz for the map (Sec. III); 20 Hz is our budget.
  rate_hz: 20.0
  # Pan/tilt sweep: left/right and up/down at 1 Hz (paper Fig. 2); amplitudes ours (±30° pan
  # widens the strip to about the 2.5 m area width at 1.5 m; ±10° tilt moves the near edge).
  pan_amplitude_deg: 30.0
  pan_frequency_hz: 1.0
  tilt_amplitude_deg: 10.0
  tilt_frequency_hz: 1.0
  # Axial depth noise sigma(d) = scale (a + b (d - c)^2) [m]: Nguyen et al. 2012 Kinect model,
  # the default of elevation_mapping's KinectSensorProcessor (reference/anchors.md B.1).
  noise_scale: 1.0
  noise_abc: [0.0012, 0.0019, 0.4]
  seed: 1

occupancy:
  # 2 cm voxels: paper Sec. III and Fig. 2; authors' octomap_server resolution 0.02.
  resolution: 0.02
  # Sensor model: octomap_server defaults (the authors ran octomap_server; anchors.md B.5).
  prob_hit: 0.7
  prob_miss: 0.4
  clamp_min: 0.12
  clamp_max: 0.97
  # Free-space clearing (ours; include/quadstep/mapping/occupancy_map.h). Only the last
  # clear_distance [m] of each ray is traversed: plain insertPointCloud traverses the whole ray
  # (~0.5 s per 19k-point scan here, reference/mujoco-2.2.2-notes.md). 0.3 m along a ray that
  # descends at >= 30° reaches >= 15 cm above the surface: enough to remove an obstacle of that
  # height in one sweep; taller ones are cleared from the rays that pass over their top.
  clear_distance: 0.3
  # No clearing within this height above the hit [m] (1.5 voxels): grazing rays would otherwise
  # carve the surface voxels next to the one they end in.
  surface_margin: 0.03
  # A voxel's mean point moving less than this [m] is not reported as a change (ours: 1/5 of
  # the 1 cm height target, so noise averaging does not trigger recomputes every scan).
  change_tolerance: 0.002
  # Running-mean window of a voxel's points (ours: converges within ~3 scans at 20 Hz, then
  # follows a slowly moving surface as an exponential average).
  max_points_per_voxel: 64

terrain:
  # Costmap grid 2 cm (paper Sec. III-A, IV-C), area of interest 2.5 m × 5.5 m (paper Sec. III-A).
  resolution: 0.02
  length: 5.5
  width: 2.5
  # Of the 5.5 m, this much behind the robot's base [m] (ours: the hind feet and a margin; the
  # authors' interest region is an ellipse ahead plus a circle of radius 1.5 behind).
  behind: 1.5
  # PCA neighbourhood ±2 voxel keys in x, y, z (authors: terrain-server 5×5×5 neighbours).
  pca_radius: 2
  # Fewer occupied neighbours than this: no normal (ours: on the 20° ramp rim cells with fewer
  # gave normals 4° off; a full 5×5 neighbourhood holds 25-40).
  min_pca_points: 10
  # Below this curvature sigma the height is the local plane at the cell centre (ours; on the
  # built-in terrains planar patches give sigma < 0.005 and edges > 0.03).
  planar_curvature: 0.02
  features:
    height_deviation:
      # Table I (paper): f_flat 0.01 m, f_max 0.06 m, T_max 1. Window ±0.06 m (12 cm wide):
      # the authors' IJRR terrain_map.yaml has square_size 0.12, which their node used as a
      # half width (a 24 cm window), while the paper speaks of a small (2 cm) window. A 24 cm
      # window is wider than the authors' own 22 cm stepping stones and would forbid every
      # stone; 12 cm leaves each stone a central foothold area and still prices its edges.
      flat: 0.01
      max: 0.06
      max_cost: 1.0
      window_half: 0.06
      window_resolution: 0.02
      # Authors' IJRR weight 1 (the only enabled feature there).
      weight: 1.0
      # min_allowed_height (absolute z, cells below are forbidden): the terrain's own value is
      # used when it has one (terrains/*.yaml, the authors' -0.10); set one here to override.
      # min_allowed_height: -0.10
    slope:
      # Table I (paper): 1° and 70°, T_max 1.
      flat_deg: 1.0
      max_deg: 70.0
      max_cost: 1.0
      # Ours: the authors disabled slope (IJRR); half weight keeps a 20° ramp cheap (0.16) but
      # not free. The total is clipped to [0, 1].
      weight: 0.5
    curvature:
      # Ours (the paper's T_c is unusable with eq. 1's sigma in [0, 1/3]; see terrain_map.h):
      # log barrier on sigma, 0 up to 0.02 (noise on a plane), T_max from 0.12 (a step edge).
      flat: 0.02
      max: 0.12
      max_cost: 1.0
      weight: 0.5
    drop:
      # Cells within `window` [m] of a known cell more than `height` [m] lower or higher get the
      # maximum cost (ours): height 0.10 as the authors' min_allowed_height below a 0 floor;
      # window 0.06 as the exact terrain (terrain::DropParams), the paper's 4 cm foothold
      # inaccuracy (Sec. III-A 1) plus the foot's radius.
      height: 0.10
      window: 0.06
      # lowest_voxel (ours): the test also reads each column's lowest occupied voxel, not only
      # its top, so a column holding two levels (a cell straddling an edge, a riser) marks the
      # edge where it is. The occupancy grid cuts an edge that does not lie on a cell boundary
      # (a yawed stone, the gap's far edge at x 0.85) so that the cell takes the higher level, and
      # without this the band came out a cell narrower than the exact one; the window was 0.08 to
      # cover that. Measured closed loop, `quadstep bench --map sensed` (tests/eval):
      #   window 0.06 with it: gap25 5 of 5 and the stepping stones 5 of 5 at solver seeds 1-5
      #     (highest touch-down 0.69; 0.74 with the retries' λ 48 and 300 cap in
      #     config/coupled.yaml), flat, pallet and stairs 3 of 3 at seeds 1-3;
      #   window 0.08 without it (the former setting): gap25 4 of 5 (a hold before the gap: the
      #     cheap cells 0.52 -> 0.93 m apart in the feet's rows, against 0.54 -> 0.92 m exact),
      #     the stones 4 of 5;
      #   window 0.06 without it: gap25 3 of 3 but the stones 1 of 3 at seeds 1-3 (touch-downs
      #     at 1.0 and 0.92 on the yawed stones' rims).
      lowest_voxel: true
      # Shadows (ours): a cell within shadow_window [m] of an unknown cell whose column a sensor
      # ray crossed at least shadow_depth [m] below the cell (the top of the crossed voxel) gets
      # the maximum cost too: the ground there is lower, and the edge hides it. Measured, closed
      # loop on the sensed stepping stones: without it the feet were planned 4-5 cm from the goal
      # platform's far edge and the start platform's sides (the planner's 4 cm unknown margin
      # the only price there; the exact edge bands are 6 cm), one touch-down at 1.0. Window 0.06:
      # the exact terrain's drop window (a shadow starts at its edge). Measured before
      # lowest_voxel (drop window 0.08, the planner at λ 64) with `quadstep bench --map sensed` at
      # solver seeds 1-5: 0.06 crossed the stones at 5 of 5 (highest
      # touch-down 0.21 / 0.00 / 0.25 / 0.17 / 0.46) and gap25 at seeds 1, 4, 5; 0.08 (the drop
      # window then) the stones at 5 of 5 (at most 0.002) and gap25 at seeds 2, 4, 5; without the
      # rule the stones at 4 of 5 and gap25 at 1, 2, 3, 5.
      # Depth 0 (was 0.01, half a voxel): the test reads the top of the 2 cm voxel the ray
      # crossed, and a ray that grazes a far edge crosses the hidden columns beyond it through the
      # surface's own voxel level first, below that level only 2-3 cm further on; with 0.01 the
      # shadow began there and priced just 3-4 cm of the rim. Measured, closed loop on the sensed
      # map, solver seeds 1-30 (`quadstep bench --map sensed --course stepping_stones --seeds
      # 1,...,30`): 0.01 crossed the stones at 28 of 30, both failures a touch-down at exact cost
      # 1.0 by stone 1's far left corner planned where the map said 0.00; 0 at 30 of 30 (highest
      # 0.72). gap25 28 of 30 with either (the same two seeds hold on the start platform); flat,
      # pallet, stairs up 9 of 9 at seeds 1-3 with either.
      shadow_window: 0.06
      shadow_depth: 0.0

loop:
  # The map in the closed loop (include/quadstep/mapping/terrain_pipeline.h, src/eval/scenario.cc).
  # Simulated seconds between scans [s]. Ours: the paper updates the map online while walking
  # (Sec. III) without a number we could use; our measured scan + insert + update takes
  # 12–17 ms (`quadstep map`, bench/mapping_bench.cc), so one scan per 0.2–0.5 s of simulated
  # time is a reasonable choice. 0.25 s: the robot moves 2.5 cm at 0.1 m/s between scans (about
  # one cell) and a crawl phase (~0.6 s) sees at least two scans.
  scan_period: 0.25
  # Scanning before the first plan, standing at the start [s of simulated time, scans at the
  # sensor rate]. Ours: one period of the 1 Hz pan/tilt sweep covers the whole strip the sensor
  # can see (to about 1.8 m ahead of the base, see sensor.tilt_deg); one scan covers a 58° wedge.
  start_scan_time: 1.0
  # The ground under the standing robot, which the sensor never sees (its view starts about
  # 0.1 m ahead of the front feet, and the hind feet step first): the plane through the four
  # foot contacts over their rectangle grown by start_floor_margin [m], put into the map as
  # points before the first plan. Proprioception, as elevation_mapping's planar floor initializer
  # (initialize_elevation_map / initialization_method 0, ETH's elevation_mapping, a flat
  # 1.2 m x 1.8 m submap at the footprint). The margin is ours: 0.05 m (foot radius + 3 cm)
  # keeps the patch within x ±0.42, y ±0.38 m at HyQ's stance, inside every start platform
  # (gap25's is x ±0.60, y ±0.40; 0.10 m already put floor beyond its side); their 1.2 x 1.8 m
  # submap would reach past it.
  start_floor: true
  start_floor_margin: 0.05
  # Further length of that patch ahead of the front feet [m] (ours): the ground under the trunk's
  # front, which the sensor on the front face never sees either (at the start the map had an
  # unknown strip at x 0.42-0.48 on gap25, and with the planner's unknown margin nothing was
  # cheap from 0.38 to 0.52). 0.10 ends the patch at x 0.52, the trunk's front face at 0.50, inside
  # every start platform (the shortest reaches x 0.60). Measured, closed loop on the sensed map,
  # solver seeds 1-3: with 0 gap25 crossed at 1 of 3 seeds (the others held before the gap
  # and gave up at x 0.26-0.28); with 0.10 at 3 of 3 (highest exact touch-down cost 0.001 / 0.142
  # / 0.164); the stepping stones unchanged (2 of 3 seeds under 0.8); flat, pallet, stairs up
  # (seed 1) reached their goals with touch-down costs of at most 0.000 / 0.000 / 0.000.
  start_floor_ahead: 0.10
  # The planner's view of the map (mapping::PlanningMap): a point costs the maximum unless the
  # four points this distance [m] away along ±x and ±y are known (four look-ups, not every cell
  # in between: a one-cell unknown strip between them is not seen). Ours: the paper's 4 cm
  # foothold inaccuracy (Sec. III-A 1); unknown ground next to a foothold may be a drop the sensor
  # could not see. Where a sensor ray crossed that ground below the foothold, the map's shadow
  # rule (terrain.features.drop.shadow_*) prices it over the wider shadow window.
  unknown_margin: 0.04
