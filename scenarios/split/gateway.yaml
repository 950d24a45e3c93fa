# hil-gateway on its own: the drives of the bench (sim backend here).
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

initial:
  gimbal_deg: [-70.0, 0.0, 75.0, 0.0]   # delta_ini (P1 Table 1)
  stepper_deg: 0.0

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
