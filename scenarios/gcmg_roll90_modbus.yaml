# P1 GCMG case (scenarios/gcmg_roll90.yaml) with the gateway on Modbus TCP drives:
# four CiA 402 gimbal servos behind 50:1 harmonic drives with 17-bit motor encoders,
# and the cluster stepper, all served by hil-drive-sim on 127.0.0.1 (or a bench's
# drives: change gateway.modbus.host and nothing else). Start the emulator first:
#   build/bin/hil-drive-sim --config scenarios/gcmg_roll90_modbus.yaml &
#   build/bin/hil run scenarios/gcmg_roll90_modbus.yaml
# In lockstep the gateway steps the emulated drives through their cycle registers, so
# the run reproduces the sim backend's result within the register quantisation.
run:
  name: gcmg_roll90_modbus
  clock: lockstep
  dt_s: 0.01                 # plant step (P1 Table 1)
  duration_s: 20.0
  step_timeout_s: 5.0
  start_timeout_s: 30.0

dds:
  domain_id: 43
  partition: bench0
  transport: loopback

cluster:
  type: gcmg
  count: 4
  skew_angle_deg: 54.73      # beta (P1 Table 1)
  wheel_inertia_kgm2: 9.5e-4 # J_s, see the J_s erratum in gcmg_roll90.yaml
  wheel_speed_rad_s: 1047.2
  stepper_inertia_kgm2: 38.0e-4

spacecraft:
  inertia_kgm2: [1.0, 1.0, 1.0]
  q0: [1.0, 0.0, 0.0, 0.0]
  omega0_deg_s: [0.0, 0.0, 0.0]

initial:
  gimbal_deg: [-70.0, 0.0, 75.0, 0.0]
  stepper_deg: 0.0

plant:
  integrator: rk4
  substeps: 1

controller:
  kp: 1.6
  kw: 3.0
  steering: gcmg_null_motion
  null_motion:
    kappa: 1.0
    gamma: [0, 0, 0, 0, 1]
    gimbal_target_deg: [0.0, 0.0, 0.0, 0.0]
    stepper_target_deg: -90.0
  gimbal_rate_max_deg_s: 50.0
  stepper_rate_max_deg_s: 50.0
  stepper_angle_limits_deg: [-180.0, 180.0]
  targets:
    - t_s: 2.0
      euler321_deg: [-90.0, 0.0, 0.0]

gateway:
  backend: modbus            # sim | modbus
  watchdog_s: 0.1
  allowed_sources: [controller]
  gimbal:                    # every gimbal drive (gimbal_drives: [...] sets them one by one)
    rate_max_deg_s: 60.0
    accel_max_deg_s2: 100000.0
    gear_ratio: 50.0         # motor revs per gimbal rev
    encoder_counts_per_rev: 131072   # 17-bit motor encoder: 9.6e-7 rad at the gimbal
    command_unit: counts_s   # target velocity 0x60FF in encoder counts/s
    command_lsb: 1.0
    feedback_unit: counts_s  # actual velocity 0x606C
    feedback_lsb: 1.0
    unit_id: 1               # drive i answers at unit_id + i (1..4)
  stepper:
    step_angle_deg: 1.8
    microsteps: 256
    rate_max_deg_s: 60.0
    max_pulse_rate_hz: 10000.0
    angle_limits_deg: [-180.0, 180.0]
    command_lsb: 0.001       # pulse-rate register in mHz
    unit_id: 5
  modbus:
    transport: tcp
    host: 127.0.0.1
    port: 1502
    timeout_s: 0.05
    drive_watchdog_s: 0.1    # the drives stop on their own 0.1 s after the gateway falls silent
    abort_connection: fault  # ... and then fault (0x8130): fault | disable_voltage | quick_stop
    layout:                  # CiA 402 objects at their index (the defaults, written out)
      word_order: high_first
      controlword: {address: 0x6040}
      statusword: {address: 0x6041}
      error_code: {address: 0x603F}
      mode: {address: 0x6060}
      target_velocity: {address: 0x60FF, words: 2}
      actual_position: {address: 0x6064, words: 2}
      actual_velocity: {address: 0x606C, words: 2}
      demand_position: {address: 0x6062, words: 2}
      limit_min: {address: 0x607D, words: 2}
      limit_max: {address: 0x607F, words: 2}
      abort_connection: {address: 0x6007}
      comm_timeout: {address: 0x100C}   # the watchdog in ms: vendor-specific on Modbus drives (README)
