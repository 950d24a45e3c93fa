# Fault injection: P1's GCMG roll with gimbal drive 2 faulting at 5 s (CiA 402 error code
# 0x7500, communication error; the sim backend's gateway.sim.faults). The gateway goes SAFE
# (gimbals ramped to zero, the stepper held), resets the drive after the hold-off and resumes
# the manoeuvre. The scenario declares that episode under expect.health, so `hil run` passes
# only if exactly it happens: one SAFE episode from 5 s naming the drive, the drive_error fault,
# no rejected command. Without the declaration the same run exits 4 (bench unhealthy).
run:
  name: faults_drive_error_at_5s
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
  resume: holdoff            # leave SAFE once the cause is gone for resume_holdoff_s
  resume_holdoff_s: 0.2
  sim:
    faults:
      error_from_s: 5.0      # gimbal drive 2 latches an error at 5 s ...
      error_drive: 2
      error_code: 29952      # ... 0x7500, CiA 402, communication error, until a fault reset

expect:
  source: "P1 section 5 (Figure 7a: the roll still settles after the episode)"
  figures:
    - {figure: final_roll_error_deg, paper: 0.55, tol: 0.5, note: "Fig. 7a, at 20 s, despite 0.2 s of SAFE"}
  health:
    safe:
      - {from_s: [5.0, 5.02], to_s: [5.1, 6.0], reason: "gimbal drive 2"}
    faults: [drive_error]
