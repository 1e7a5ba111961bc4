# Terrain mapping (paper Sec. III): depth sensor, OctoMap occupancy map, terrain costmap.
# Sources: "paper" (the T-RO paper), "authors" (their terrain-server / octomap_server configs,
# reference/hyq-and-authors-parameters.md §2.1), "ours". Measurements: docs/mapping.md.

sensor:
  # Sensor position on the trunk (base frame), m: the trunk's front face, 5 cm up. Paper Fig. 2
  # (RGB-D camera on a pan/tilt unit at the front); numbers ours.
  mount_position: [0.5, 0.0, 0.05]
  # Centre tilt below the horizon, deg. Ours: ground from ~0.1 to 1.4 m ahead of the sensor,
  # see docs/mapping.md#sensor.
  tilt_deg: 55.0
  # Field of view, deg: the paper's Asus Xtion (Fig. 2), 58° × 45°.
  fov_horizontal_deg: 58.0
  fov_vertical_deg: 45.0
  # Rays per scan, 160 × 120 (the Xtion's QQVGA mode). Ours: sized to the 50 ms budget
  # (bench/mapping_bench.cc).
  width: 160
  height: 120
  # Range, m: max from the authors' octomap_server launch; min ours (no simulated blind zone).
  min_range: 0.2
  max_range: 1.5
  # Scan rate, Hz. Ours: the paper needs >= 2 Hz (Sec. III); 20 Hz is our budget.
  rate_hz: 20.0
  # Pan/tilt sweep, deg and Hz: 1 Hz left/right and up/down (paper Fig. 2); amplitudes ours,
  # see docs/mapping.md#sensor.
  pan_amplitude_deg: 30.0
  pan_frequency_hz: 1.0
  tilt_amplitude_deg: 10.0
  tilt_frequency_hz: 1.0
  # Depth error model: xtion (the paper's Asus Xtion PRO Live, Sec. VI and Fig. 2) or kinect (the
  # former model: axial noise along the ray only). docs/mapping.md#sensor-model.
  model: xtion
  # Scale of the random noise (axial and lateral); 0 = an ideal sensor (exact depths, every
  # return, no outliers), for tests.
  noise_scale: 1.0
  # Axial depth noise sigma(z) = a + b (z - c)^2, m: Nguyen, Izadi & Lovell 2012 ("Modeling Kinect
  # sensor noise for improved 3D reconstruction and tracking", 3DIMPVT, their fit for incidence
  # 10-60 deg), the default of elevation_mapping's KinectSensorProcessor (reference/anchors.md
  # B.1). The Xtion PRO Live has the Kinect's PrimeSense PS1080 depth engine, and Gonzalez-Jorge
  # et al. 2013 ("Metrological evaluation of Microsoft Kinect and Asus Xtion sensors",
  # Measurement 46) measured both alike. kinect: on the distance along the ray; xtion: on the
  # depth z along the optical axis. The noise must-show's "sigma = 1 cm constant" is
  # noise_abc=[0.01,0,0.4].
  noise_abc: [0.0012, 0.0019, 0.4]
  # Share of the returns replaced by a depth drawn uniformly in [min_range, max_range] along the
  # ray (both models). Ours: "a few" (issue 22), 0.1 % = ~19 of 19200 a scan; the noise must-show
  # uses 0.01.
  outlier_fraction: 0.001
  xtion:
    # Depth camera focal length, px at VGA 640x480 (OpenNI's default for the Xtion/Kinect depth
    # camera, 570.3), and the projector-camera baseline, m (Khoshelham & Elberink 2012, "Accuracy
    # and resolution of Kinect depth data for indoor mapping applications", Sensors 12: 7.5 cm).
    focal_px: 570.3
    baseline: 0.075
    # Disparity quantization, px: the PS1080 reports disparity in 1/8 px (Khoshelham & Elberink
    # 2012), so depth comes in steps dz = z^2 (1/8) / (f b): 2.9 mm at 1 m, 6.6 mm at 1.5 m.
    disparity_step_px: 0.125
    # Nguyen 2012's incidence term of the axial noise, k / sqrt(z) theta^2 / (pi/2 - theta)^2, m.
    noise_angle_k: 0.0001
    # Lateral noise sigma_L = (l0 + l1 theta / (pi/2 - theta)) z / f, px: Nguyen 2012 (0.8 px and
    # 0.035 px; their 0.8-0.85 px spread over 10-60 deg).
    lateral_px: 0.8
    lateral_angle_px: 0.035
    # No return beyond this incidence angle (to the surface normal, from the neighbouring
    # pixels), deg: Nguyen 2012 measured up to ~70-80 deg before the depth image drops out; ours
    # 75 (a floor 0.65 m below the sensor stays in view to 2.5 m, beyond max_range).
    grazing_limit_deg: 75.0
    # Depth discontinuities: a pixel whose depth differs from a 4-neighbour's by more than
    # edge_jump x its depth (ours: 3 %, what a surface at ~78 deg gives between 160x120 pixels)
    # returns nothing with probability edge_dropout (ours: the PS1080's correlation window
    # straddles both surfaces and loses about every other edge pixel).
    edge_jump: 0.03
    edge_dropout: 0.5
  seed: 1                   # random seed of the depth noise (ours)

occupancy:
  # Voxel size, m: paper Sec. III and Fig. 2; authors' octomap_server resolution 0.02.
  resolution: 0.02
  # Sensor model (hit/miss probabilities and clamps): octomap_server defaults (anchors.md B.5).
  prob_hit: 0.7
  prob_miss: 0.4
  clamp_min: 0.12
  clamp_max: 0.97
  # Free-space clearing along only the last clear_distance of each ray, m. Ours: whole rays cost
  # ~0.5 s a scan, see docs/mapping.md#occupancy-map.
  clear_distance: 0.3
  # No clearing within this height above the hit, m (1.5 voxels). Ours: grazing rays;
  # docs/mapping.md#occupancy-map.
  surface_margin: 0.03
  # A voxel's mean point moving less than this is not a change, m. Ours: 1/5 of the 1 cm target.
  change_tolerance: 0.002
  # Running-mean window of a voxel's points. Ours: converges within ~3 scans at 20 Hz.
  max_points_per_voxel: 64
  # Scans that must hit an occupied voxel before the costmap reads it. Ours: OctoMap marks a
  # voxel occupied at its first hit, so one outlier (sensor.outlier_fraction) would become a
  # surface; 2 drops isolated returns, and real surface is hit in ~10 scans of a sweep.
  # docs/mapping.md#outliers-and-min-hits.
  min_hits: 2

terrain:
  # Costmap grid, m (paper Sec. III-A, IV-C); area of interest length × width, m (paper Sec. III-A).
  resolution: 0.02
  length: 5.5
  width: 2.5
  # Of the length, this much behind the robot's base, m. Ours: the hind feet and a margin.
  behind: 1.5
  # PCA neighbourhood, ± voxel keys in x, y, z (authors: terrain-server 5×5×5 neighbours).
  pca_radius: 2
  # Fewer occupied neighbours than this: no normal. Ours: measured on the 20° ramp, see
  # docs/mapping.md#feature-layers.
  min_pca_points: 10
  # Below this curvature sigma (eq. 1) the height is the local plane at the cell centre. Ours.
  planar_curvature: 0.02
  # Isolated returns (outliers hit in occupancy.min_hits scans): a voxel is a column's surface only
  # with at least min_support other occupied voxels within +-pca_radius keys (a plane gives ~24,
  # a stone's corner ~10; ours), and, as the column's top, with at least top_hit_ratio of the hits
  # of the voxels up to 2 keys below it (ours: the upper tail of 1 cm depth noise is hit in a few
  # scans, the surface in nearly every one). docs/mapping.md#outliers-and-min-hits.
  min_support: 4
  top_hit_ratio: 0.25
  features:
    height_deviation:
      # Table I (paper): f_flat, f_max (m), T_max. Window half width and resolution, m: ours
      # (12 cm, not the authors' 24 cm), see docs/mapping.md#feature-layers.
      flat: 0.01
      max: 0.06
      max_cost: 1.0
      window_half: 0.06
      window_resolution: 0.02
      # Feature weight: authors' IJRR weight 1 (the only enabled feature there).
      weight: 1.0
      # min_allowed_height (absolute z, m, cells below are forbidden): the terrain's own value is
      # used when it has one (terrains/*.yaml, the authors' -0.10); set one here to override.
      # min_allowed_height: -0.10
    slope:
      # Table I (paper): 1° and 70°, T_max 1.
      flat_deg: 1.0
      max_deg: 70.0
      max_cost: 1.0
      # Feature weight. Ours: the authors disabled slope; half keeps a 20° ramp cheap (0.16). The
      # total is clipped to [0, 1].
      weight: 0.5
    curvature:
      # Ours (the paper's T_c is unusable with eq. 1's sigma, see terrain_map.h): log barrier on
      # sigma, 0 up to `flat`, T_max from `max` (a step edge); feature weight 0.5.
      flat: 0.02
      max: 0.12
      max_cost: 1.0
      weight: 0.5
    friction:
      # Exact costmap only (terrain::TerrainSpec::set_min_friction; a depth sensor sees no
      # friction, and the sensed map carries no friction layer yet): cells whose friction
      # coefficient (terrains/*.yaml `friction`, per element) is below `min` cost the maximum, so
      # the planners step around an icy patch instead of finding it by slipping. Ours: 0.3, the
      # WBC's inner pyramid μ/√2 = 0.21 then still holds a 10° slope's tan 10° = 0.18 with the
      # crawl's small horizontal forces; the HyQ terrains' 0.7 is far above it.
      min: 0.3
    drop:
      # Cells within `window` (m) of a cell `height` (m) lower or higher cost the maximum. Ours: the
      # authors' min_allowed_height, exact window; docs/mapping.md#drop-rule-and-straddling-columns.
      height: 0.10
      window: 0.06
      # Also read each column's lowest voxel (straddling columns). Ours: measured, see
      # docs/mapping.md#drop-rule-and-straddling-columns.
      lowest_voxel: true
      # Shadows: cells within shadow_window (m) of an unknown column a ray crossed shadow_depth (m)
      # below them cost the maximum. Ours: measured, see docs/mapping.md#shadows.
      shadow_window: 0.06
      shadow_depth: 0.0

loop:  # the map in the closed loop (mapping/terrain_pipeline.h, eval/scenario.cc)
  # Simulated seconds between scans, s. Ours: ~one 2 cm cell of travel;
  # docs/mapping.md#scanning-in-the-loop.
  scan_period: 0.25
  # Scanning while standing before the first plan, s of simulated time. Ours: one 1 Hz sweep.
  start_scan_time: 1.0
  # Put the plane through the standing feet into the map, over their rectangle grown by the
  # margin, m (elevation_mapping's floor initializer). Ours: docs/mapping.md#start-floor.
  start_floor: true
  start_floor_margin: 0.05
  # Further length of that patch ahead of the front feet, m. Ours: measured on gap25, see
  # docs/mapping.md#start-floor.
  start_floor_ahead: 0.10
  # A point costs the maximum unless the points this far along ±x and ±y are known, m. Ours: the
  # paper's 4 cm foothold inaccuracy (Sec. III-A 1); docs/mapping.md#unknown-margin.
  unknown_margin: 0.04
