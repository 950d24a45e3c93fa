# P1 VSCMG case, PAPER REPLICATION: -90 deg roll with four VSCMGs in a pyramid
# (Papakonstantinou, Lappas, Kostopoulos 2021, section 5, Figures 5-6, Tables 1-2).
#
# plant.vscmg_wheel_model: paper_replication reproduces P1's figures with P1's wheel
# bookkeeping: each step the wheels restart from Omega_des without any reaction on the
# body, Omega_{k+1} = Omega_des + Omega_dot_k dt (docs/design.md#erratum-vscmg-wheels). That is NOT momentum-
# conserving (the run loses ~26 % of |H| over 20 s); vscmg_roll90_physical.yaml is the
# physical run. J_s erratum (docs/design.md#erratum-js): Table 1 prints J_s = 9.5e-5 kg m^2; P1's other
# figures (m(0) = 0.446, "1.15 Nms") follow from 9.5e-4, with J_t = J_g = 9.5e-5.
# controller.vscmg.compensate_omega_x_h: false follows P1 eq. 11/19 (b = T_c), which gives P1's
# pitch/yaw deviations (-0.18 / +0.9 deg); see the comment there.
run:
  name: vscmg_roll90_paper
  clock: lockstep
  dt_s: 0.01                 # P1 Table 1
  duration_s: 20.0           # P1 Table 1
  step_timeout_s: 5.0
  start_timeout_s: 30.0

dds:
  domain_id: 42
  partition: bench0
  transport: loopback

cluster:
  type: vscmg                # variable-speed wheels, no stepper (P1 section 2.1)
  count: 4
  skew_angle_deg: 54.73      # beta (P1 Table 1)
  wheel_inertia_kgm2: 9.5e-4 # J_s, see erratum above
  wheel_speed_rad_s: 1047.2  # Omega_des, 10000 rpm (P1 Tables 1-2)
  transverse_inertia_kgm2: 9.5e-5   # J_t (P1 Table 1)
  gimbal_inertia_kgm2: 9.5e-5       # J_g (P1 Table 1)

spacecraft:
  inertia_kgm2: [1.0, 1.0, 1.0]   # diagonal J (P1 Table 1)
  q0: [1.0, 0.0, 0.0, 0.0]
  omega0_deg_s: [0.0, 0.0, 0.0]

initial:
  gimbal_deg: [-70.0, 0.0, 75.0, 0.0]   # delta_ini (P1 Table 1)

plant:
  integrator: rk4
  substeps: 1
  fidelity: full_order                  # J_s, J_t, J_g terms of P1 eq. 1, 8-10
  vscmg_wheel_model: paper_replication  # P1's bookkeeping, see the header

controller:
  kp: 1.6                    # K_p (P1 Table 1)
  kw: 3.0                    # K_omega (P1 Table 1)
  steering: vscmg_weighted   # P1 eq. 23-29
  vscmg:                     # P1 Table 2
    zeta: 1.0e-4
    w_rw0: 6.0e5
    w_cmg: 10.0
    rho: 1.0
    g_rw: 1.0
    g_cmg: 0.0
    # P1 eq. 11 and 19 (R p_dot = T_c) request T_c itself for the VSCMG, unlike the GCMG's
    # eq. 42 (T_c - omega x h). Left uncompensated, omega x h disturbs pitch and yaw: this
    # reproduces P1's "maximum deviation of the attitude angle about pitch and yaw is -0.18 deg
    # and 0.9 deg" (section 5, Fig. 5b) and brings the final gimbals to -74.28 / 71.11 deg
    # (P1: -74.3 / 71.1). With compensation (the default) pitch/yaw stay within 0.001 deg.
    compensate_omega_x_h: false
  gimbal_rate_max_deg_s: 50.0   # delta_dot_th, common scaling (P1 eq. 87)
  targets:
    - t_s: 2.0
      euler321_deg: [-90.0, 0.0, 0.0]

gateway:
  backend: sim
  watchdog_s: 0.1
  gimbal:
    rate_max_deg_s: 60.0
    accel_max_deg_s2: 100000.0   # P1 gimbal rates change within one step
  wheels:
    commanded: true              # VSCMG: the wheel speed commands are executed
    speed_max_rad_s: 2000.0
    accel_max_rad_s2: 100000.0   # P1 wheel accelerations change within one step
  stepper:                       # present on the drive bus, unused (no stepper in a VSCMG cluster)
    step_angle_deg: 1.8
    microsteps: 256
    rate_max_deg_s: 60.0
    angle_limits_deg: [-180.0, 180.0]

# P1's VSCMG figures (section 5, Figures 5-6).
expect:
  source: "P1 section 5, Figures 5 and 6 (paper-replication wheel model)"
  figures:
    - {figure: final_gimbal_1_deg, paper: -74.3, tol: 0.3, note: "Fig. 5e"}
    - {figure: final_gimbal_3_deg, paper: 71.1, tol: 0.3, note: "Fig. 5e"}
    - {figure: initial_manipulability_A, paper: 0.446, tol: 0.005, note: "Fig. 5h, t = 0 (m of C1)"}
    - {figure: min_manipulability_A, paper: 0.149, tol: 0.005, note: "Fig. 5h"}
    - {figure: min_manipulability_A_t_s, paper: 2.9, tol: 0.1, note: "Fig. 5h, near 2.9 s"}
    - {figure: final_manipulability_A, paper: 0.47, tol: 0.005, note: "Fig. 5h, steady state"}
    - {figure: max_wheel_deviation_pct, paper: 0.31, tol: 0.01, note: "Fig. 6, at t = 2 s"}
    - {figure: max_abs_omega_x_deg_s, paper: 18.9, tol: 0.2, note: "Fig. 5c"}
    - {figure: min_pitch_deg, paper: -0.18, tol: 0.05, note: "Fig. 5b, needs compensate_omega_x_h: false"}
    - {figure: max_yaw_deg, paper: 0.9, tol: 0.05, note: "Fig. 5b, needs compensate_omega_x_h: false"}
