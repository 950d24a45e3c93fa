# P1 GCMG case: -90 deg roll with four SGCMGs in a pyramid plus the cluster stepper
# (Papakonstantinou, Lappas, Kostopoulos 2021, Tables 1 and 3).
#
# J_s erratum (docs/design.md#erratum-js): Table 1 prints J_s = 9.5e-5 kg m^2, but every other P1
# figure (m(0) = 0.446, "1.15 Nms" = 2 h_f cos(beta), all GCMG results) follows from
# J_s = 9.5e-4 kg m^2 (h_f = J_s * Omega = 0.9948 N m s). We use 9.5e-4.
run:
  name: gcmg_roll90
  clock: lockstep            # lockstep | realtime
  dt_s: 0.01                 # plant step (P1 Table 1)
  duration_s: 20.0           # P1 Table 1
  step_timeout_s: 5.0        # lockstep: a peer silent this long is named in an error
  start_timeout_s: 30.0      # how long the plant waits for its peers to appear

dds:
  domain_id: 42              # tests override with a private id
  partition: bench0          # one partition per bench
  transport: loopback        # loopback | shm | udp_loopback | network

cluster:
  type: gcmg                 # gcmg: pyramid of SGCMGs + cluster stepper (P1 section 2.2)
  count: 4
  skew_angle_deg: 54.73      # beta (P1 Table 1)
  wheel_inertia_kgm2: 9.5e-4 # J_s, see erratum above
  wheel_speed_rad_s: 1047.2  # Omega, 10000 rpm (P1 Table 1)
  stepper_inertia_kgm2: 38.0e-4  # J_cmg^zz (P1 Table 1)

spacecraft:
  inertia_kgm2: [1.0, 1.0, 1.0]   # diagonal J (P1 Table 1)
  q0: [1.0, 0.0, 0.0, 0.0]        # q_ini (P1 section 4)
  omega0_deg_s: [0.0, 0.0, 0.0]

initial:
  gimbal_deg: [-70.0, 0.0, 75.0, 0.0]   # delta_ini (P1 Table 1)
  stepper_deg: 0.0

plant:
  integrator: rk4            # rk4 (physics default) | euler_exp (P1's Euler + eq. 86)
  substeps: 1                # integration substeps per plant step

controller:
  kp: 1.6                    # K_p (P1 Table 1)
  kw: 3.0                    # K_omega (P1 Table 1)
  steering: gcmg_null_motion # moore_penrose | gcmg_null_motion (P1 eq. 43 / 53)
  null_motion:
    kappa: 1.0                          # P1 Table 3
    gamma: [0, 0, 0, 0, 1]              # selects theta_z only (P1 Table 3)
    gimbal_target_deg: [0.0, 0.0, 0.0, 0.0]
    stepper_target_deg: -90.0           # theta_z,des (P1 Table 3)
  gimbal_rate_max_deg_s: 50.0           # delta_dot_th, common scaling (P1 eq. 87)
  stepper_rate_max_deg_s: 50.0          # theta_z_dot_sat (P1 Table 1)
  stepper_angle_limits_deg: [-180.0, 180.0]
  targets:                              # step command; before the first, all commands are zero
    - t_s: 2.0
      euler321_deg: [-90.0, 0.0, 0.0]   # q_des = [cos(-45 deg), sin(-45 deg), 0, 0]

gateway:
  backend: sim               # sim | modbus
  watchdog_s: 0.1            # command loss -> SAFE (steady clock)
  gimbal:
    rate_max_deg_s: 60.0     # drive limit, above the controller's 50 deg/s
    accel_max_deg_s2: 100000.0   # P1 gimbal rates change within one step
  stepper:
    step_angle_deg: 1.8
    microsteps: 256
    rate_max_deg_s: 60.0
    angle_limits_deg: [-180.0, 180.0]

# P1's GCMG figures (section 5, Figures 7-8) with the tolerances of the paper check.
expect:
  source: "P1 section 5, Figures 7 and 8"
  figures:
    - {figure: max_abs_omega_x_deg_s, paper: 18.7, tol: 0.2, note: "Fig. 7c"}
    - {figure: final_roll_error_deg, paper: 0.55, tol: 0.05, note: "Fig. 7a, at 20 s"}
    - {figure: final_gimbal_1_deg, paper: 2.3, tol: 0.6, note: "Fig. 7e"}
    - {figure: final_gimbal_2_deg, paper: 4.9, tol: 0.6, note: "Fig. 7e"}
    - {figure: final_gimbal_3_deg, paper: 128.5, tol: 0.6, note: "Fig. 7e"}
    - {figure: final_gimbal_4_deg, paper: -54.0, tol: 0.6, note: "Fig. 7e"}
    - {figure: min_manipulability_R, paper: 0.466, tol: 0.005, note: "Fig. 7h"}
    - {figure: min_manipulability_R_t_s, paper: 2.15, tol: 0.02, note: "Fig. 7h"}
    - {figure: min_manipulability_A, paper: 0.166, tol: 0.005, note: "Fig. 7h"}
    - {figure: min_manipulability_A_t_s, paper: 2.4, tol: 0.03, note: "Fig. 7h"}
    - {figure: final_manipulability_A, paper: 1.22, tol: 0.005, note: "Fig. 7h, steady state"}
    - {figure: stepper_rate_saturated_until_s, paper: 2.5, tol: 0.05, note: "Fig. 8b"}
    - {figure: gimbal_rate_saturated_until_s, paper: 2.37, tol: 0.03, note: "Fig. 7f"}
    - {figure: final_theta_z_deg, paper: -90.0, tol: 0.1, note: "Fig. 8a"}
    - {figure: min_pitch_deg, paper: -1.0, tol: 0.1, note: "Fig. 7b"}
    - {figure: max_yaw_deg, paper: 0.53, tol: 0.05, note: "Fig. 7b"}
