# hil-controller on its own: what a flight computer replacing it must be told.
# Start the three by hand, in any order; see README "Starting each process by hand".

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
  wheel_inertia_kgm2: 9.5e-4 # J_s; Table 1 prints 9.5e-5, see docs/design.md#erratum-js
  wheel_speed_rad_s: 1047.2  # Omega, 10000 rpm (P1 Table 1)
  stepper_inertia_kgm2: 38.0e-4  # J_cmg^zz (P1 Table 1)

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
