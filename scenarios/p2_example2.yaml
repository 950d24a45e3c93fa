# P2 example 2: effect of the singularity avoidance parameter (Ford & Hall 2000, Tables 1
# and 3, Figures 4-5), case 2: SDA with alpha = alpha_0 exp(-k_sigma sigma_33^2) (eq. 87).
#
# A rest-to-rest reorientation started from the singular gimbal state [-90, 0, 90, 0] deg
# (an elliptic singularity, see `hil analyze`), with P2's Lyapunov law (eq. 47, omega_f = 0)
# and acceleration steering (eq. 56-57) sending eq. 57's gimbal torques to the full-order
# model driven by them (eq. 30-35).
# Case 1 is `avoidance.rule: eq61`; case 3 is `lambda0: 0.5` with eq87. P2's claim is
# qualitative: eq. 87 gives a smoother produced torque than eq. 61 and the attitudes are
# nearly identical at 50 s; tests/physics/test_p2_scenarios.cpp runs the three cases.
# Geometry and inertias as in p2_example1.yaml (docs/design.md#erratum-p2-inertia).
run:
  name: p2_example2
  clock: lockstep
  dt_s: 0.01
  duration_s: 50.0           # P2: "nearly identical at the 50-s point"
  step_timeout_s: 5.0
  start_timeout_s: 30.0

dds:
  domain_id: 42
  partition: bench0
  transport: loopback

cluster:
  type: sgcmg
  count: 4
  skew_angle_deg: 54.74      # P2 Table 1
  wheel_inertia_kgm2: 0.05   # I_sw (P2 Table 1)
  wheel_speed_rad_s: 36.0    # h_swr = 1.8 N m s (P2 Table 1)
  transverse_inertia_kgm2: 0.04   # I_t (docs/design.md#erratum-p2-inertia)
  gimbal_inertia_kgm2: 0.03       # I_g (docs/design.md#erratum-p2-inertia)
  frame_spin_inertia_kgm2: 0.0

spacecraft:
  inertia_kgm2: [86.2, 85.1, 113.6]   # I (P2 Table 1)
  q0: [0.5, 0.5, 0.5, 0.5]            # q_0 (P2 Table 3)
  omega0_deg_s: [0.0, 0.0, 0.0]       # omega_0 (P2 Table 3)

initial:
  gimbal_deg: [-90.0, 0.0, 90.0, 0.0] # delta_0 (P2 Table 3, singular)
  gimbal_rate_deg_s: [0.0, 0.0, 0.0, 0.0]

plant:
  integrator: rk4
  substeps: 1
  fidelity: full_order       # P2 eq. 30-35
  gimbal_input: torque       # the gimbal torques g_g drive the model (P2 eq. 31-32); rate: the measured motion

controller:
  torque_law: lyapunov       # L_r = K omega + k q_err_v + h x omega (P2 eq. 47)
  kp: 1.0                    # k, N m (P2 Table 3)
  kw: 1.0                    # K = diag(1, 1, 1) kg m^2/s (P2 Table 3)
  steering: sda              # P2 eq. 71-72
  avoidance:
    lambda0: 0.1             # alpha_0, cases 1 and 2 (P2 Table 3)
    rule: eq87               # case 2 (eq. 61 is case 1)
    k_sigma: 10.0            # P2 case 2
  gimbal_loop: acceleration  # P2 eq. 56-57
  gimbal_command: torque     # send eq. 57's gimbal torques (rate: send eq. 56's rates to rate servos)
  k_delta_per_s: 1.0         # K_delta (P2 Table 3)
  gimbal_rate_max_deg_s: 100.0   # P2 has no saturation
  targets:
    - t_s: 0.0
      q: [0.0, 0.0, 0.0, 1.0]   # q_f (P2 Table 3)

gateway:
  backend: sim
  watchdog_s: 0.1
  gimbal:
    mode: torque             # torque-driven gimbals (the sim is an ideal torque amplifier)
    torque_max_Nm: 1.0       # far above eq. 57's needs here (max 0.025 N m in example 1, 0.065 in 2)
    rate_max_deg_s: 120.0
    accel_max_deg_s2: 1.0e5
  stepper:
    step_angle_deg: 1.8
    microsteps: 256
    rate_max_deg_s: 60.0
    angle_limits_deg: [-180.0, 180.0]

# P2 states no numbers for this example; its comparison of cases 1-3 (smoothness,
# attitude at 50 s) runs in tests/physics/test_p2_scenarios.cpp.
expect:
  source: "P2 Table 3"
  figures:
    - {figure: min_sigma_min, paper: 0, tol: 1.0e-9, note: "started from a singular gimbal state"}
