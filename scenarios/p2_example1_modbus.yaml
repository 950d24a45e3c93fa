# P2 example 1 (scenarios/p2_example1.yaml, the same file but for the gateway) with the
# gimbals on CiA 402 drives in cyclic synchronous torque over Modbus TCP: four direct-drive
# gimbal torque motors (rated 0.1 N m, 17-bit encoders) and the cluster stepper, all
# served by hil-drive-sim on 127.0.0.1 (or a bench's drives: change gateway.modbus.host
# and nothing else). Start the emulator first:
#   build/bin/hil-drive-sim --config scenarios/p2_example1_modbus.yaml &
#   build/bin/hil run scenarios/p2_example1_modbus.yaml
# Torques travel as per mille of the rated torque (0.1 mN m per LSB), so the run
# reproduces the sim backend's result within that quantisation. The drives apply the
# torques; the plant integrates the gimbal dynamics from the torques they report
# (actual torque 0x6077); their measured angles are recorded, not fed back.
# In realtime (hil run --clock realtime, hil-drive-sim --clock realtime) the gateway keeps
# its 1 ms period on most cycles because each drive takes one request per cycle (function
# 23 on the process-data registers below): about 0.5 ms for the five drives, where the
# objects at their index and functions 3/16 take 24 requests and 2.4 ms
# (build/bin/hil-bench-modbus). On a loaded 2-CPU machine some periods still overrun
# (counted, reported); run.gateway_period_s: 0.002 leaves room.
#
# P2 example 1: singular direction avoidance near a singularity (Ford & Hall 2000,
# "Singular Direction Avoidance Steering for Control-Moment Gyros", Tables 1-2, Fig. 3).
#
# A constant torque L_r = [0, -0.5, 0.5] N m, perpendicular to the singular direction
# [1, 1, 1]/sqrt(3), is requested from a gimbal state next to that singularity, with the
# gimbals already moving at rates that give L_r. No attitude loop (torque_law: constant).
# The full-order model (P2 eq. 30-35) driven by gimbal torques, with P2's acceleration
# steering (eq. 54-57): the controller sends eq. 57's torques to torque-driven gimbals.
# The controller runs SDA and, as a reference that is never commanded, SR on the same D
# and L_r, so P2 eq. 80 (SDA's error never exceeds SR's) is checked at every step.
# Geometry and inertias as read in docs/design.md#erratum-p2-geometry and #erratum-p2-inertia: P1's pyramid, I_s = 0.05, I_t = 0.04,
# I_g = 0.03 kg m^2 (Table 1's I_lg as the gimbal frame's transverse inertia).
run:
  name: p2_example1_modbus
  clock: lockstep
  dt_s: 0.001                # 1 ms: K_delta = 100 1/s needs a step well below 1/K_delta
  duration_s: 2.0            # P2 Fig. 3
  step_timeout_s: 5.0
  start_timeout_s: 30.0

dds:
  domain_id: 42
  partition: bench0
  transport: loopback

cluster:
  type: sgcmg                # four SGCMGs in a pyramid, no stepper
  count: 4
  skew_angle_deg: 54.74      # P2 Table 1
  wheel_inertia_kgm2: 0.05   # I_sw (P2 Table 1)
  wheel_speed_rad_s: 36.0    # h_swr = I_sw Omega = 1.8 N m s (P2 Table 1)
  transverse_inertia_kgm2: 0.04   # I_t = I_tw + I_lg (docs/design.md#erratum-p2-inertia)
  gimbal_inertia_kgm2: 0.03       # I_g = I_tw + I_gg (docs/design.md#erratum-p2-inertia)
  frame_spin_inertia_kgm2: 0.0    # I_sg (P2 Table 1)

spacecraft:
  inertia_kgm2: [86.2, 85.1, 113.6]   # I (P2 Table 1)
  q0: [1.0, 0.0, 0.0, 0.0]
  omega0_deg_s: [0.0, 0.0, 0.0]       # omega_0 (P2 Table 2)

initial:
  gimbal_deg: [13.5, -13.5, -54.3, 54.3]            # delta_0 (P2 Table 2)
  # delta_dot_0: P2 Table 2 prints [5.54, 9.20, 10.82, -1.98], rounded to 0.01 deg/s, which
  # misses L_r by 2e-4 N m. "A set of gimbal rates that are providing the desired torque":
  # Table 2's rates plus the smallest (Moore-Penrose) correction with D delta_dot_0 = L_r.
  gimbal_rate_deg_s: [5.439531, 9.101550, 10.989378, -1.817696]

plant:
  integrator: rk4
  substeps: 1
  fidelity: full_order       # P2 eq. 30-35
  gimbal_input: torque       # the gimbal torques g_g drive the model (P2 eq. 31-32); rate: the measured motion

controller:
  torque_law: constant
  constant_torque_Nm: [0.0, -0.5, 0.5]   # L_r (P2 Table 2)
  steering: sda              # P2 eq. 71-72
  reference_steering: singularity_robust # P2 eq. 60, shadow only: its error is reported
  avoidance:
    lambda0: 0.5             # alpha_0 (P2 Table 2)
    mu: 1.0
    rule: eq61               # alpha = alpha_0 exp(-mu det(D D^T)) (P2 eq. 61)
  gimbal_loop: acceleration  # P2 eq. 56-57
  gimbal_command: torque     # send eq. 57's gimbal torques (rate: send eq. 56's rates to rate servos)
  k_delta_per_s: 100.0       # K_delta (P2 Table 2)
  gimbal_rate_max_deg_s: 100.0   # far above what the run needs: P2 has no saturation

gateway:
  backend: modbus            # sim | modbus
  watchdog_s: 0.1
  gimbal:
    mode: torque             # CiA 402 cyclic synchronous torque (mode 10)
    torque_max_Nm: 0.25      # far above eq. 57's needs here (max 0.025 N m in example 1)
    rated_torque_Nm: 0.1     # the motors' rated torque (0x6076): the drives must report 100 mN m
    rate_max_deg_s: 120.0
    accel_max_deg_s2: 1.0e6
    encoder_counts_per_rev: 131072   # 17-bit encoder on the gimbal axis (gear 1)
    command_unit: counts_s   # (the velocity registers; unused in torque mode)
    command_lsb: 1.0
    feedback_unit: counts_s  # actual velocity 0x606C
    feedback_lsb: 1.0
    unit_id: 1               # drive i answers at unit_id + i (1..4)
  stepper:                   # present on the drive bus, unused (no stepper in an SGCMG cluster)
    step_angle_deg: 1.8
    microsteps: 256
    rate_max_deg_s: 60.0
    angle_limits_deg: [-180.0, 180.0]
    command_lsb: 0.001       # pulse-rate register in mHz
    unit_id: 5
  modbus:
    transport: tcp
    host: 127.0.0.1
    port: 1502
    timeout_s: 0.05
    # Drives that map their process data onto adjacent registers (the feedback from 0x5100)
    # and take function 23: each drive's setpoint and feedback are one request per cycle.
    read_write_multiple: true
    layout:
      statusword: {address: 0x5100}
      error_code: {address: 0x5101}
      actual_position: {address: 0x5102, words: 2}
      actual_velocity: {address: 0x5104, words: 2}
      actual_torque: {address: 0x5106}
      demand_position: {address: 0x5107, words: 2}

# P2's claims for this example (section "Singular Direction Avoidance Example", Fig. 3).
# P2 prints no numbers; the tolerances separate SDA from SR (SR, same run with
# `steering: singularity_robust`: 2001 violations, in-plane error 0.048 N m).
expect:
  source: "P2 eq. 80 and Fig. 3"
  figures:
    - {figure: eq80_violations, paper: 0, tol: 0, note: "eq. 80: SDA's error never exceeds SR's (same D, L_r)"}
    - {figure: max_torque_error_inplane_Nm, to_s: 0.1, paper: 0, tol: 0.005, note: "Fig. 3: zero error orthogonal to the singular direction"}
