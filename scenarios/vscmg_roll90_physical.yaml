# P1 VSCMG case, PHYSICAL wheels: -90 deg roll with four VSCMGs in a pyramid
# (Papakonstantinou, Lappas, Kostopoulos 2021, section 5, Figures 5-6, Tables 1-2).
#
# plant.vscmg_wheel_model: physical: the wheels keep the speed they reach, so the cluster
# momentum J_s Omega_i s_i is conserved with the body's (to ~1e-12 over 20 s with RK4).
# P1's printed VSCMG figures are not momentum-conserving (docs/design.md#erratum-vscmg-wheels): here the wheels
# change speed by ~10 %, not 0.31 %, the gimbals end near -90 / +87 deg and m(20 s) is
# ~0.15; the manoeuvre still completes. vscmg_roll90_paper.yaml replicates P1.
# J_s erratum (docs/design.md#erratum-js): Table 1 prints J_s = 9.5e-5 kg m^2; P1's other figures
# (m(0) = 0.446, "1.15 Nms") follow from 9.5e-4, with J_t = J_g = 9.5e-5.
run:
  name: vscmg_roll90_physical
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
  vscmg_wheel_model: physical           # momentum-conserving, see the header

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

# What a physical VSCMG run must show (P1 section 5 claims, docs/design.md#erratum-vscmg-wheels for the rest).
expect:
  source: "P1 section 5 (the manoeuvre completes); physical wheels"
  figures:
    - {figure: final_roll_error_deg, paper: 0.5, tol: 0.5, note: "requirement: below 1 deg at 20 s"}
    - {figure: initial_manipulability_A, paper: 0.446, tol: 0.005, note: "Fig. 5h, t = 0"}
    - {figure: max_abs_omega_x_deg_s, paper: 18.9, tol: 0.2, note: "Fig. 5c"}
