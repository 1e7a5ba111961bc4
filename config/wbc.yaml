# Whole-body controller (paper Sec. V). Gains and weights are ours unless a source is named.
# Notes and measurements: docs/wbc.md.
virtual_model:                 # eq. (16), diagonal gains
  kp_com: [200.0, 200.0, 200.0]    # 1/s²: ~2.3 Hz, critically damped with kd below
  kd_com: [28.0, 28.0, 28.0]       # 1/s: 2·√kp
  kp_base: [200.0, 200.0, 200.0]   # 1/s² on the rotation vector e(R_d R_bᵀ)
  kd_base: [28.0, 28.0, 28.0]
swing:                         # attractor on the reference foot trajectory, eqs. (25)-(26)
  kp: [900.0, 900.0, 900.0]        # 1/s²: ~4.8 Hz, stiff enough for a 0.5 s swing
  kd: [60.0, 60.0, 60.0]
  # Swing task as equality rows (25)-(26) (the paper) or a cost of weight weights.swing (false,
  # ours: measured on the stairs, see docs/wbc.md#swing-task-as-a-cost).
  as_constraint: false
weights:                       # Q of eq. (21) and W of eq. (20)
  com: [1.0, 1.0, 1.0]             # per (m/s²)² of CoM acceleration error
  base: [1.0, 1.0, 1.0]            # per (rad/s²)² of base angular acceleration error
  # per (m/s²)² of swing-foot acceleration error (swing.as_constraint false). Ours: far above
  # com/base, so the QP does not swing a leg to help the trunk; docs/wbc.md#swing-task-as-a-cost.
  swing: 100.0
  regularization_qdd: 1.0e-6       # keeps the problem strictly convex; far below the tasks
  regularization_force: 1.0e-8     # per N²: picks the least-norm (cone-centred) force split
friction:                      # eqs. (27)-(28)
  mu: 0.7                          # the paper's conservative estimate (Sec. VI-D); where the terrain says nothing; [0.01, 5]
  from_terrain: true               # μ at each foot from the terrain (its `friction`, per element); ours
  inner_pyramid: true              # μ/√2 per tangent: the square pyramid inside the true cone
  terrain_normal: true             # cones about the terrain normal (false: world z)
  lambda_min: 5.0                  # N: keeps stance feet loaded (unilateral contact ≥ 0)
  lambda_max: 1500.0               # N: ~1.8 × body weight per leg
contact_ramp:                  # smooth unloading before lift-off / loading after touch-down
  time: 0.1                        # s
  lambda_floor: 10.0               # N: λ_max at the instant of lift-off
joint_limits:                  # eq. (32): reach the end-stop with zero velocity within Δt
  horizon_ticks: 10                # Δt = 10 dt (the paper)
pd:                            # joint PD of eq. (34): feedback around the IK set-points
  kp_haa: 150.0
  kp_hfe: 150.0
  kp_kfe: 150.0
  kd_haa: 5.0
  kd_hfe: 5.0
  kd_kfe: 5.0
torque_limits:                 # τ_min(q), τ_max(q) of eq. (30), N·m, piecewise linear in q [rad].
  # HyQ fact sheet: a flat 150 N·m (the linkages' shape over the range is not modelled;
  # docs/wbc.md#contacts-and-limits).
  haa: {q: [-3.2, 3.2], tau_min: [-150.0, -150.0], tau_max: [150.0, 150.0]}
  hfe: {q: [-3.2, 3.2], tau_min: [-150.0, -150.0], tau_max: [150.0, 150.0]}
  kfe: {q: [-3.2, 3.2], tau_min: [-150.0, -150.0], tau_max: [150.0, 150.0]}
