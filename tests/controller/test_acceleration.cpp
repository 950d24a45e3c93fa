// P2 (Ford & Hall 2000) acceleration steering, eq. 54-57 (acceleration.hpp), checked
// against its definitions, against the truth plant (ClusterPlant, full_order) and by an
// energy balance; and the GcmgController options built on it (gimbal_loop acceleration,
// torque_law constant | lyapunov, reference_steering).
//
// Cluster: P2's 4-CMG pyramid (Table 1): skew 54.74 deg, I_sw = 0.05 kg m^2, Omega = 36
// rad/s (h = 1.8 N m s), I_t = 0.04, I_g = 0.03, I_sg = 0 kg m^2; spacecraft J =
// diag(86.2, 85.1, 113.6) kg m^2. The gcmg variant adds a stepper (J_zz = 0.2 kg m^2).
// Signs: t_i = g_i x s_i (P1's transverse axis) = -P2's a_t.
#include "hil/controller/acceleration.hpp"
#include "hil/controller/gcmg_controller.hpp"
#include "hil/controller/steering.hpp"
#include "hil/plant/cluster_plant.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <string>
#include <vector>

using hil::att::kDeg;
using hil::core::ClusterParams;
using hil::core::ClusterType;
using hil::core::GcmgCluster;
using namespace hil::controller;

namespace {

ClusterParams p2_params(ClusterType type) {
  ClusterParams p;
  p.type = type;
  p.count = 4;
  p.skew_angle = 54.74 * kDeg;
  p.wheel_inertia = 0.05;
  p.wheel_speed = 36.0;  // h = 1.8 N m s
  p.transverse_inertia = 0.04;
  p.gimbal_inertia = 0.03;
  p.frame_spin_inertia = 0.0;
  p.stepper_inertia = 0.2;  // gcmg only
  return p;
}

Eigen::Matrix3d p2_J() { return Eigen::Vector3d(86.2, 85.1, 113.6).asDiagonal(); }

Eigen::VectorXd deg4(double a, double b, double c, double d) {
  return (Eigen::VectorXd(4) << a, b, c, d).finished() * kDeg;
}

// I_cmg written out from the axes of core::GcmgCluster (not acceleration.cpp's helper).
Eigen::Matrix3d inertia_by_hand(const GcmgCluster& c, const Eigen::VectorXd& d, double th) {
  const auto& p = c.params();
  const Eigen::Matrix3d rz = hil::core::Rz(th);
  const Eigen::Matrix3Xd S = rz * c.spin_axes(d), G = rz * c.gimbal_axes();
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  for (int i = 0; i < c.count(); ++i) {
    const Eigen::Vector3d s = S.col(i), g = G.col(i), t = g.cross(s);
    I += p.spin_inertia() * s * s.transpose() + p.transverse_inertia * t * t.transpose() +
         p.gimbal_inertia * g * g.transpose();
  }
  return I;
}

hil::plant::PlantParams p2_plant(ClusterType type) {
  hil::plant::PlantParams p;
  p.cluster = p2_params(type);
  p.fidelity = hil::plant::Fidelity::kFullOrder;
  p.integrator = hil::plant::Integrator::kRk4;
  p.substeps = 1;
  p.inertia_B = p2_J();
  p.q0_BN = hil::att::from_axis_angle(Eigen::Vector3d(1, -2, 0.5), 0.4);
  p.omega0_B = Eigen::Vector3d(0.3, -0.2, 0.25);  // large enough for every gyroscopic term to count
  p.initial.gimbal_angle = deg4(20, -35, 50, 10);
  p.initial.stepper_angle = type == ClusterType::kGcmg ? 0.4 : 0.0;
  p.duration_s = 0.0;
  return p;
}

const Eigen::VectorXd kHeldRates = (Eigen::VectorXd(4) << 0.5, -0.3, 0.8, -0.6).finished();  // rad/s
constexpr double kHeldStepperRate = 0.4;                                                    // rad/s

ActuatorMotion motion_of(const hil::PlantStateData& s, const Eigen::VectorXd& rates, double stepper_rate) {
  ActuatorMotion m;
  m.delta = s.gimbal_angle;
  m.delta_dot = rates;
  m.delta_ddot = Eigen::VectorXd::Zero(rates.size());
  m.theta_z = s.stepper_angle;
  m.theta_z_dot = stepper_rate;
  return m;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// 1. D of P2 eq. 54 and I_cmg
// ---------------------------------------------------------------------------------------

TEST(Acceleration, CmgInertiaIsTheSumOfTheAxisInertias) {
  for (ClusterType type : {ClusterType::kSgcmg, ClusterType::kGcmg}) {
    GcmgCluster c(p2_params(type));
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    for (int k = 0; k < 20; ++k) {
      const Eigen::VectorXd d = Eigen::VectorXd::NullaryExpr(4, [&] { return u(rng); });
      const double th = type == ClusterType::kGcmg ? u(rng) : 0.0;
      EXPECT_LT((cmg_inertia(c, d, th) - inertia_by_hand(c, d, th)).norm(), 1e-15);
    }
    // Every CMG's (s, t, g) is orthonormal: trace = N (I_s + I_t + I_g), whatever delta.
    EXPECT_NEAR(cmg_inertia(c, deg4(10, 20, 30, 40), 0.0).trace(), 4 * (0.05 + 0.04 + 0.03), 1e-14);
  }
}

TEST(Acceleration, P2JacobianIsJacobianBWhenTransverseEqualsSpinInertia) {
  for (ClusterType type : {ClusterType::kSgcmg, ClusterType::kGcmg}) {
    ClusterParams p = p2_params(type);
    p.transverse_inertia = p.spin_inertia();
    GcmgCluster c(p);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    for (int k = 0; k < 20; ++k) {
      const Eigen::VectorXd d = Eigen::VectorXd::NullaryExpr(4, [&] { return u(rng); });
      const double th = type == ClusterType::kGcmg ? u(rng) : 0.0;
      const Eigen::Vector3d w(u(rng), u(rng), u(rng));  // large: rad/s
      const Eigen::Matrix3Xd D = p2_torque_jacobian(c, d, th, w);
      EXPECT_LT((D - c.jacobian_B(d, th)).norm(), 1e-14 * c.h_f()) << to_string(type);
    }
  }
}

// D delta_dot = d/dt(h_wheels) + 1/2 dI_cmg/dt omega_C (P2 eq. 54 with omega_f = 0): the
// derivative of I_cmg along delta_dot by a central difference of cmg_inertia.
// I_cmg varies at 2 delta, so the central difference's truncation relative to the first
// derivative is eps^2/6 (2 |delta_dot|)^2 ~ 3e-10 for eps = 1e-5 and |delta_dot| <= 2 rad/s
// (3e-8 observed with eps = 1e-4, as predicted); rounding 1e-16 * 0.2 / eps ~ 2e-12 N m
// against a term >= 4e-3 N m: ~5e-10.
TEST(Acceleration, P2JacobianMatchesItsDefinitionByFiniteDifference) {
  for (ClusterType type : {ClusterType::kSgcmg, ClusterType::kGcmg}) {
    GcmgCluster c(p2_params(type));
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    const double eps = 1e-5;
    double worst = 0.0, smallest_term = 1e300;
    for (int k = 0; k < 50; ++k) {
      const Eigen::VectorXd d = Eigen::VectorXd::NullaryExpr(4, [&] { return 1.5 * u(rng); });
      const Eigen::VectorXd dd = Eigen::VectorXd::NullaryExpr(4, [&] { return u(rng); });
      const double th = type == ClusterType::kGcmg ? u(rng) : 0.0;
      const Eigen::Vector3d w(u(rng), u(rng), u(rng));
      const Eigen::Vector3d Ddd = p2_torque_jacobian(c, d, th, w) * dd;
      const Eigen::Matrix3d Idot = (cmg_inertia(c, d + eps * dd, th) - cmg_inertia(c, d - eps * dd, th)) / (2 * eps);
      const Eigen::Vector3d wheels = c.jacobian_B(d, th) * dd;  // d/dt (h_f s_i) = h_f t_i delta_dot_i
      const Eigen::Vector3d term = Ddd - wheels;                 // the (I_s - I_t) part of eq. 54
      const Eigen::Vector3d expect = 0.5 * Idot * w;
      worst = std::max(worst, (term - expect).norm() / expect.norm());
      smallest_term = std::min(smallest_term, expect.norm());
    }
    std::cout << "[p2_torque_jacobian " << to_string(type) << "] worst |D dd - A dd - 1/2 dI/dt w| / |1/2 dI/dt w| = "
              << worst << " (smallest |1/2 dI/dt w| " << smallest_term << " N m)\n";
    EXPECT_GT(smallest_term, 1e-3);  // the term tested is not negligible
    EXPECT_LT(worst, 1e-8);  // observed ~5e-10 (see the log)
  }
}

// ---------------------------------------------------------------------------------------
// 2. body_acceleration against the plant
// ---------------------------------------------------------------------------------------

// Held rates over steps of h: the plant's omega(t) is smooth between the rate jumps, so a
// central difference over two steps with the SAME held rates is omega_dot at the middle.
// Expected error: truncation h^2/6 |omega'''| ~ 1e-9 relative (|omega'''| ~ |omega_dot|
// times (rate)^2 ~ 1 (rad/s)^2), RK4 error h^4 ~ 1e-16, rounding 1e-16 |omega| / h ~ 3e-13
// rad/s^2 against |omega_dot| ~ 1e-2 rad/s^2.
TEST(Acceleration, BodyAccelerationMatchesThePlant) {
  for (ClusterType type : {ClusterType::kSgcmg, ClusterType::kGcmg}) {
    const bool stepper = type == ClusterType::kGcmg;
    hil::plant::ClusterPlant plant(p2_plant(type));
    const double h = 1e-4;
    const double sr = stepper ? kHeldStepperRate : 0.0;
    double worst = 0.0, mag = 0.0;
    plant.advance(kHeldRates, sr, h);  // the rate jump (an impulse) happens here, before s0
    for (int k = 0; k < 200; ++k) {
      const hil::PlantStateData s0 = plant.state();
      plant.advance(kHeldRates, sr, h);
      const hil::PlantStateData s1 = plant.state();
      plant.advance(kHeldRates, sr, h);
      const hil::PlantStateData s2 = plant.state();
      const Eigen::Vector3d fd = (s2.omega_B - s0.omega_B) / (2 * h);
      const Eigen::Vector3d wd = body_acceleration(plant.cluster(), p2_J(), motion_of(s1, kHeldRates, sr), s1.omega_B);
      worst = std::max(worst, (wd - fd).norm() / fd.norm());
      mag = std::max(mag, fd.norm());
      for (int j = 0; j < 50; ++j) plant.advance(kHeldRates, sr, h);  // move on through the configurations
    }
    std::cout << "[body_acceleration vs plant " << to_string(type) << "] worst |wd - fd| / |fd| = " << worst
              << " over 200 states, |omega_dot| up to " << mag << " rad/s^2\n";
    EXPECT_GT(mag, 1e-3);
    // Observed ~1e-10 .. 1e-9 (see the log); 1e-7 leaves two orders of margin and is still
    // far below any missing term (the smallest, the I_g delta_dot g part, is ~1e-3 relative).
    EXPECT_LT(worst, 1e-7) << to_string(type);
  }
}

// delta_ddot and theta_z_ddot: the plant takes rate changes as impulses at fixed H, so a
// jump Delta rate = a tau of the held rates changes omega by tau times the acceleration
// terms of body_acceleration (omega is linear in the rates at fixed H and configuration).
// The jump is seen after a tiny interval eta; the drift that differs between the two
// branches, eta (omega_dot_new - omega_dot_old), is ~eta (h / I_g) ~ 70 eta relative to
// the impulse (5e-8 observed with eta = 1e-9), so eta = 1e-12; rounding of omega
// (1e-16 * 0.3 rad/s) / tau against ~2e-3 rad/s^2: ~1e-11.
TEST(Acceleration, AccelerationTermsMatchThePlantImpulse) {
  for (ClusterType type : {ClusterType::kSgcmg, ClusterType::kGcmg}) {
    const bool stepper = type == ClusterType::kGcmg;
    hil::plant::ClusterPlant base(p2_plant(type));
    const double sr = stepper ? kHeldStepperRate : 0.0;
    base.advance(kHeldRates, sr, 1e-2);
    const Eigen::VectorXd a = (Eigen::VectorXd(4) << 3.0, -2.0, 1.5, 4.0).finished();  // rad/s^2
    const double a_z = stepper ? -2.5 : 0.0;
    const double tau = 1e-3, eta = 1e-12;
    hil::plant::ClusterPlant same = base, jumped = base;
    same.advance(kHeldRates, sr, eta);
    jumped.advance(kHeldRates + tau * a, sr + tau * a_z, eta);
    const Eigen::Vector3d from_plant = (jumped.state().omega_B - same.state().omega_B) / tau;

    ActuatorMotion m = motion_of(base.state(), kHeldRates, sr);
    const Eigen::Vector3d w = base.state().omega_B;
    const Eigen::Vector3d w_dot0 = body_acceleration(base.cluster(), p2_J(), m, w);
    m.delta_ddot = a;
    m.theta_z_ddot = a_z;
    const Eigen::Vector3d from_law = body_acceleration(base.cluster(), p2_J(), m, w) - w_dot0;
    const double rel = (from_law - from_plant).norm() / from_plant.norm();
    std::cout << "[body_acceleration rate terms " << to_string(type) << "] |law - plant impulse| / |.| = " << rel
              << " (|term| " << from_plant.norm() << " rad/s^2)\n";
    EXPECT_GT(from_plant.norm(), 1e-4);
    EXPECT_LT(rel, 1e-8);  // see above: ~1e-10 expected

    // The same impulse on each gimbal: its momentum about g_i, I_g (g_i . omega_C +
    // delta_dot_i), jumps by tau times the acceleration part of eq. 57 (I_g (g . omega_dot_C +
    // delta_ddot); the other terms of eq. 57 do not depend on the accelerations).
    const GcmgCluster& c = base.cluster();
    const Eigen::Matrix3Xd G = hil::core::Rz(base.state().stepper_angle) * c.gimbal_axes();
    const auto about_g = [&](const hil::PlantStateData& s, const Eigen::VectorXd& rates, double st_rate) {
      const Eigen::Vector3d wC = s.omega_B + st_rate * Eigen::Vector3d::UnitZ();
      return Eigen::VectorXd(c.params().gimbal_inertia * (G.transpose() * wC + rates));
    };
    const Eigen::VectorXd jump = (about_g(jumped.state(), kHeldRates + tau * a, sr + tau * a_z) -
                                  about_g(same.state(), kHeldRates, sr)) / tau;
    const Eigen::VectorXd gg0 = gimbal_torque(c, motion_of(base.state(), kHeldRates, sr), w, w_dot0);
    const Eigen::VectorXd gg_a = gimbal_torque(c, m, w, w_dot0 + from_law);
    const double rel_g = (gg_a - gg0 - jump).norm() / jump.norm();
    std::cout << "[gimbal_torque rate terms " << to_string(type) << "] |law - plant impulse| / |.| = " << rel_g
              << " (|term| " << jump.norm() << " N m)\n";
    EXPECT_GT(jump.norm(), 1e-2);
    EXPECT_LT(rel_g, 1e-8);
  }
}

// ---------------------------------------------------------------------------------------
// 3. gimbal_torque (P2 eq. 57) by energy
// ---------------------------------------------------------------------------------------

namespace {

// Kinetic energy of body + gimbal frames + wheels (sgcmg: omega_C = omega):
//   T = 1/2 w^T J w + sum_i [1/2 w_G^T I_i w_G + J_s Omega (s_i . w) + 1/2 J_s Omega^2],
//   w_G = w + delta_dot_i g_i, I_i = I_s s s^T + I_t t t^T + I_g g g^T.
double kinetic_energy(const GcmgCluster& c, const Eigen::Matrix3d& J, const hil::PlantStateData& s,
                      const Eigen::VectorXd& rates) {
  const auto& p = c.params();
  const Eigen::Vector3d& w = s.omega_B;
  const Eigen::Matrix3Xd S = c.spin_axes(s.gimbal_angle), G = c.gimbal_axes();
  double T = 0.5 * w.dot(J * w);
  for (int i = 0; i < c.count(); ++i) {
    const Eigen::Vector3d sv = S.col(i), g = G.col(i), t = g.cross(sv);
    const Eigen::Matrix3d I = p.spin_inertia() * sv * sv.transpose() + p.transverse_inertia * t * t.transpose() +
                              p.gimbal_inertia * g * g.transpose();
    const Eigen::Vector3d wG = w + rates[i] * g;
    const double Om = s.wheel_speed[i];
    T += 0.5 * wG.dot(I * wG) + p.wheel_inertia * Om * sv.dot(w) + 0.5 * p.wheel_inertia * Om * Om;
  }
  return T;
}

Eigen::VectorXd spin_rates(const GcmgCluster& c, const hil::PlantStateData& s) {  // s_i . omega
  return c.spin_axes(s.gimbal_angle).transpose() * s.omega_B;
}

}  // namespace

// dT/dt = sum g_g,i delta_dot_i + sum tau_w,i Omega_i with tau_w,i = J_s d/dt(s_i . omega)
// (the wheel motors keep Omega constant). Independent of eq. 57: T, its rate and the wheel
// torques come from the plant's motion by central differences; omega_dot for
// gimbal_torque from the same difference. Errors as for the body acceleration (~1e-9
// relative), plus rounding of T (~150 J * 1e-16 / 2h ~ 1e-10 W against ~0.1-1 W).
TEST(Acceleration, GimbalTorqueBalancesTheKineticEnergy) {
  for (double frame_spin : {0.0, 0.01}) {
    hil::plant::PlantParams pp = p2_plant(ClusterType::kSgcmg);
    pp.cluster.frame_spin_inertia = frame_spin;  // I_s = J_s + I_sg differs from J_s
    hil::plant::ClusterPlant plant(pp);
    const GcmgCluster& c = plant.cluster();
    const double h = 1e-4, Js = pp.cluster.wheel_inertia;
    double worst = 0.0, worst_abs = 0.0, p_min = 1e300, p_gim_max = 0.0, p_wheel_max = 0.0;
    plant.advance(kHeldRates, 0.0, h);
    for (int k = 0; k < 200; ++k) {
      const hil::PlantStateData s0 = plant.state();
      plant.advance(kHeldRates, 0.0, h);
      const hil::PlantStateData s1 = plant.state();
      plant.advance(kHeldRates, 0.0, h);
      const hil::PlantStateData s2 = plant.state();
      ASSERT_EQ(s1.wheel_speed, Eigen::VectorXd::Constant(4, 36.0));
      const double dT = (kinetic_energy(c, pp.inertia_B, s2, kHeldRates) -
                         kinetic_energy(c, pp.inertia_B, s0, kHeldRates)) / (2 * h);
      const Eigen::Vector3d w_dot = (s2.omega_B - s0.omega_B) / (2 * h);
      const Eigen::VectorXd gg = gimbal_torque(c, motion_of(s1, kHeldRates, 0.0), s1.omega_B, w_dot);
      const Eigen::VectorXd tau_w = Js * (spin_rates(c, s2) - spin_rates(c, s0)) / (2 * h);
      const double p_gim = gg.dot(kHeldRates), p_wheel = tau_w.dot(s1.wheel_speed);
      const double err = std::abs(dT - (p_gim + p_wheel));
      worst_abs = std::max(worst_abs, err);
      worst = std::max(worst, err / (std::abs(p_gim) + std::abs(p_wheel)));
      p_min = std::min(p_min, std::abs(dT));
      p_gim_max = std::max(p_gim_max, std::abs(p_gim));
      p_wheel_max = std::max(p_wheel_max, std::abs(p_wheel));
      for (int j = 0; j < 50; ++j) plant.advance(kHeldRates, 0.0, h);
    }
    std::cout << "[gimbal_torque energy, I_sg " << frame_spin << "] worst |dT/dt - P| = " << worst_abs
              << " W, relative to |P_gimbal| + |P_wheel|: " << worst << "; |P_gimbal| up to " << p_gim_max
              << " W, |P_wheel| up to " << p_wheel_max << " W, |dT/dt| >= " << p_min << " W\n";
    EXPECT_GT(p_gim_max, 1e-2);  // both drives do real work: the balance is not 0 = 0
    EXPECT_GT(p_wheel_max, 1e-2);
    // Observed ~6e-9 (see the log); a wrong sign or a missing term of eq. 57 (the smallest,
    // I_g g . omega_dot, is ~1e-3 of the power) would show at >= 1e-4.
    EXPECT_LT(worst, 1e-7);
  }
}

// Euler's law for each gimbal assembly (frame + wheel) about its centre: the bearings take
// every torque but the one about g_i, which is the drive's, so g_g,i = g_i . dh_i/dt|_N with
// h_i = I_i (omega_C + delta_dot_i g_i) + J_s Omega s_i and dh/dt|_N = dh/dt|_B + omega x h.
// Covers the stepper (omega_C = omega + theta_z_dot e_z, axes turning with Rz(theta_z)),
// which the energy balance above cannot (the stepper's torque is not known). dh/dt|_B by
// a central difference of the plant's states; same error budget as above.
TEST(Acceleration, GimbalTorqueIsEulersLawForEachGimbal) {
  for (ClusterType type : {ClusterType::kSgcmg, ClusterType::kGcmg}) {
    const bool stepper = type == ClusterType::kGcmg;
    hil::plant::PlantParams pp = p2_plant(type);
    pp.cluster.frame_spin_inertia = 0.01;
    hil::plant::ClusterPlant plant(pp);
    const GcmgCluster& c = plant.cluster();
    const auto& cp = pp.cluster;
    const double h = 1e-4, sr = stepper ? kHeldStepperRate : 0.0;
    const auto momenta = [&](const hil::PlantStateData& s) {  // h_i as columns, body frame
      const Eigen::Matrix3d rz = hil::core::Rz(s.stepper_angle);
      const Eigen::Matrix3Xd S = rz * c.spin_axes(s.gimbal_angle), G = rz * c.gimbal_axes();
      const Eigen::Vector3d wC = s.omega_B + sr * Eigen::Vector3d::UnitZ();
      Eigen::Matrix3Xd hs(3, 4);
      for (int i = 0; i < 4; ++i) {
        const Eigen::Vector3d sv = S.col(i), g = G.col(i), t = g.cross(sv);
        const Eigen::Matrix3d I = cp.spin_inertia() * sv * sv.transpose() +
                                  cp.transverse_inertia * t * t.transpose() + cp.gimbal_inertia * g * g.transpose();
        hs.col(i) = I * (wC + kHeldRates[i] * g) + cp.wheel_inertia * s.wheel_speed[i] * sv;
      }
      return hs;
    };
    double worst = 0.0, mag = 0.0;
    plant.advance(kHeldRates, sr, h);
    for (int k = 0; k < 200; ++k) {
      const hil::PlantStateData s0 = plant.state();
      plant.advance(kHeldRates, sr, h);
      const hil::PlantStateData s1 = plant.state();
      plant.advance(kHeldRates, sr, h);
      const hil::PlantStateData s2 = plant.state();
      const Eigen::Matrix3Xd h1 = momenta(s1), h_dot_B = (momenta(s2) - momenta(s0)) / (2 * h);
      const Eigen::Matrix3Xd G = hil::core::Rz(s1.stepper_angle) * c.gimbal_axes();
      Eigen::VectorXd euler(4);
      for (int i = 0; i < 4; ++i) euler[i] = G.col(i).dot(h_dot_B.col(i) + s1.omega_B.cross(h1.col(i)));
      const Eigen::Vector3d w_dot = (s2.omega_B - s0.omega_B) / (2 * h);
      const Eigen::VectorXd gg = gimbal_torque(c, motion_of(s1, kHeldRates, sr), s1.omega_B, w_dot);
      worst = std::max(worst, (gg - euler).norm() / euler.norm());
      mag = std::max(mag, euler.norm());
      for (int j = 0; j < 50; ++j) plant.advance(kHeldRates, sr, h);
    }
    std::cout << "[gimbal_torque vs Euler per gimbal " << to_string(type) << "] worst |g_g - g.dh/dt| / |.| = "
              << worst << ", |g_g| up to " << mag << " N m\n";
    EXPECT_GT(mag, 0.1);
    // Observed <= 2e-9 (see the log); the smallest term, I_g d/dt(g . omega_C), is ~1e-3 of g_g.
    EXPECT_LT(worst, 1e-7) << to_string(type);
  }
}

// ---------------------------------------------------------------------------------------
// Controller: gimbal_loop acceleration, torque_law constant | lyapunov, reference_steering
// ---------------------------------------------------------------------------------------

namespace {

ControllerParams p2_controller(ClusterType type, Steering law = Steering::kMoorePenrose) {
  ControllerParams p;
  p.cluster = p2_params(type);
  p.steering = law;
  p.gimbal_rate_max = 1e3;
  p.stepper_rate_max = 1e3;
  p.stepper_angle_min = -100;
  p.stepper_angle_max = 100;
  p.dt_s = 0.01;
  p.k_delta = 20.0;  // k dt = 0.2: the command is neither the measured nor the desired rate
  p.spacecraft_inertia_B = p2_J();
  p.kp = 20.0;
  p.kw = 60.0;
  p.avoidance.h_ref = 1.8;
  p.avoidance.n_ref = 4;
  hil::AttitudeTargetData t;
  t.q_des = quat_from_euler321(Eigen::Vector3d(-5, 2, 1) * kDeg);
  p.targets = {t};
  return p;
}

hil::PlantStateData moving_state(ClusterType type) {
  hil::PlantStateData s;
  s.step = 3;
  s.t_s = 0.03;
  s.q_BN = hil::att::from_axis_angle(Eigen::Vector3d(1, 0.2, -0.1), -3 * kDeg);
  s.omega_B = Eigen::Vector3d(0.05, -0.03, 0.04);
  s.gimbal_angle = deg4(20, -35, 50, 10);
  s.gimbal_rate = (Eigen::VectorXd(4) << 0.02, -0.05, 0.03, 0.01).finished();
  s.stepper_angle = type == ClusterType::kGcmg ? 0.3 : 0.0;
  s.stepper_rate = type == ClusterType::kGcmg ? 0.02 : 0.0;
  return s;
}

}  // namespace

// With I_t = I_s, D = A and both loops steer the same R: the acceleration loop commands
// delta_dot + dt K_delta (u_des - delta_dot) (P2 eq. 56) with u_des the rate loop's rates.
TEST(Acceleration, Eq57TorquesDriveTheTorquePlantAlongTheRatePlant) {
  // Two independent implementations of P2's gimbal dynamics: the torque-driven plant
  // integrates eq. 31-33 with g_g as input; gimbal_torque() + body_acceleration() give the
  // g_g that holds the rates constant (delta_ddot = 0). Fed those torques, held over each
  // small step h, the torque plant must follow the rate plant that holds the same rates,
  // with an error that is the zero-order hold's: first order in h, so halving h halves it.
  // The gcmg variant has its cluster turned but the stepper still: a stepper rate step is
  // an impulse that a free gimbal (torque mode) and a rate servo (rate mode) answer
  // differently, which is physics, not the equations under test.
  for (ClusterType type : {ClusterType::kSgcmg, ClusterType::kGcmg}) {
    hil::plant::PlantParams pr = p2_plant(type);
    pr.initial.gimbal_rate = deg4(5, -8, 3, 6);
    hil::plant::PlantParams pt = pr;
    pt.gimbal_input = hil::plant::GimbalInput::kTorque;
    const GcmgCluster c(pr.cluster);
    const auto deviation = [&](double h) {
      hil::plant::ClusterPlant rate(pr), torque(pt);
      const int steps = static_cast<int>(std::lround(0.5 / h));
      for (int k = 0; k < steps; ++k) {
        const auto& x = torque.state();
        const ActuatorMotion m{x.gimbal_angle, x.gimbal_rate, Eigen::VectorXd::Zero(4), x.stepper_angle, 0.0, 0.0};
        torque.advance_torque(gimbal_torque(c, m, x.omega_B, body_acceleration(c, p2_J(), m, x.omega_B)), 0.0, h);
        rate.advance(pr.initial.gimbal_rate, 0.0, h);
      }
      return (torque.state().gimbal_rate - rate.state().gimbal_rate).norm() +
             (torque.state().omega_B - rate.state().omega_B).norm();
    };
    const double e1 = deviation(2e-4), e2 = deviation(1e-4);
    std::cout << hil::core::to_string(type) << ": eq. 57 torques on the torque plant vs held rates over 0.5 s: "
              << "|d rates| + |d omega| " << e1 << " (h 2e-4 s), " << e2 << " (h 1e-4 s), ratio " << e1 / e2 << "\n";
    // A wrong or missing term of eq. 31/57 (the gyroscopic h_w (t . omega) is 0.5 N m here,
    // ~17 rad/s^2 on I_g) would give an h-independent error of rad/s, not one that halves.
    EXPECT_NEAR(e1 / e2, 2.0, 0.1);
    EXPECT_LT(e2, 1e-3);
  }
}

TEST(AccelerationLoop, CommandsP2Eq56TowardsTheRateLoopsRates) {
  for (ClusterType type : {ClusterType::kSgcmg, ClusterType::kGcmg}) {
    ControllerParams pr = p2_controller(type);
    pr.cluster.transverse_inertia = pr.cluster.spin_inertia();
    ControllerParams pa = pr;
    pa.gimbal_loop = GimbalLoop::kAcceleration;
    GcmgController rate_loop{pr}, accel_loop{pa};
    const auto s = moving_state(type);
    hil::ControllerStatusData sr, sa;
    const auto cr = rate_loop.compute(s, &sr);
    const auto ca = accel_loop.compute(s, &sa);
    ASSERT_FALSE(sr.invalid_state);
    ASSERT_FALSE(sa.invalid_state);
    EXPECT_FALSE(sa.gimbal_rate_saturated);
    const Eigen::VectorXd expect = s.gimbal_rate + pa.dt_s * pa.k_delta * (cr.gimbal_rate_cmd - s.gimbal_rate);
    EXPECT_LT((ca.gimbal_rate_cmd - expect).norm(), 1e-12) << to_string(type);
    EXPECT_GT((ca.gimbal_rate_cmd - cr.gimbal_rate_cmd).norm(), 1e-3);  // not the rate loop's command
    EXPECT_NEAR(ca.stepper_rate_cmd, cr.stepper_rate_cmd, 1e-12);     // the stepper stays rate-steered
    EXPECT_LT((sa.torque_request_B - sr.torque_request_B).norm(), 1e-12);
    EXPECT_TRUE(sr.gimbal_accel_cmd.size() == 0 && sr.gimbal_torque_cmd.size() == 0);  // rate loop: empty
    ASSERT_EQ(sa.gimbal_accel_cmd.size(), 4);
    EXPECT_LT((sa.gimbal_accel_cmd - (ca.gimbal_rate_cmd - s.gimbal_rate) / pa.dt_s).norm(), 1e-9);
    ASSERT_EQ(sa.gimbal_torque_cmd.size(), 4);
    EXPECT_TRUE(sa.gimbal_torque_cmd.allFinite());
  }
}

// With P2's I_t != I_s the acceleration loop steers D of eq. 54, not A: u_des = D# b.
// Its torques are eq. 57 with the omega_dot of that motion.
TEST(AccelerationLoop, SteersP2JacobianAndReportsEq57) {
  for (ClusterType type : {ClusterType::kSgcmg, ClusterType::kGcmg}) {
    const bool stepper = type == ClusterType::kGcmg;
    ControllerParams pa = p2_controller(type);
    pa.gimbal_loop = GimbalLoop::kAcceleration;
    GcmgController c{pa};
    const auto s = moving_state(type);
    hil::ControllerStatusData st;
    const auto cmd = c.compute(s, &st);
    ASSERT_FALSE(st.invalid_state);
    const GcmgCluster& cl = c.cluster();
    const Eigen::Vector3d wC = s.omega_B + (stepper ? s.stepper_rate : 0.0) * Eigen::Vector3d::UnitZ();
    Eigen::MatrixXd R = stepper ? cl.full_jacobian(s.gimbal_angle, s.stepper_angle, s.omega_B)
                                : Eigen::MatrixXd(cl.jacobian_B(s.gimbal_angle, s.stepper_angle));
    R.leftCols(4) = p2_torque_jacobian(cl, s.gimbal_angle, s.stepper_angle, wC);
    EXPECT_GT((R.leftCols(4) - cl.jacobian_B(s.gimbal_angle, s.stepper_angle)).norm(), 1e-5);
    const Eigen::VectorXd u = moore_penrose(R, st.torque_request_B);
    const Eigen::VectorXd expect = s.gimbal_rate + pa.dt_s * pa.k_delta * (u.head(4) - s.gimbal_rate);
    EXPECT_LT((cmd.gimbal_rate_cmd - expect).norm(), 1e-12) << to_string(type);
    Eigen::VectorXd meas(R.cols());
    meas.head(4) = s.gimbal_rate;
    if (stepper) meas[4] = s.stepper_rate;
    EXPECT_LT((st.torque_produced_B - R * meas).norm(), 1e-14);
    EXPECT_LT(st.command_error_Nm, 1e-12);  // MP solves R u = b exactly off singularities

    ActuatorMotion m{s.gimbal_angle, s.gimbal_rate, st.gimbal_accel_cmd, s.stepper_angle,
                     stepper ? s.stepper_rate : 0.0, 0.0};  // first call: theta_z_ddot history is 0
    const Eigen::Vector3d w_dot = body_acceleration(cl, p2_J(), m, s.omega_B);
    EXPECT_LT((st.gimbal_torque_cmd - gimbal_torque(cl, m, s.omega_B, w_dot)).norm(), 1e-12);
  }
}

TEST(AccelerationLoop, NeedsTheMeasuredRates) {
  for (ClusterType type : {ClusterType::kSgcmg, ClusterType::kGcmg}) {
    ControllerParams pr = p2_controller(type);
    ControllerParams pa = pr;
    pa.gimbal_loop = GimbalLoop::kAcceleration;
    GcmgController rate_loop{pr}, accel_loop{pa};
    auto s = moving_state(type);
    s.gimbal_rate.resize(0);
    hil::ControllerStatusData sr, sa;
    const auto cr = rate_loop.compute(s, &sr);
    const auto ca = accel_loop.compute(s, &sa);
    EXPECT_TRUE(sa.invalid_state);
    EXPECT_EQ(ca.gimbal_rate_cmd, Eigen::VectorXd::Zero(4));
    EXPECT_EQ(ca.stepper_rate_cmd, 0.0);
    EXPECT_FALSE(sr.invalid_state);
    EXPECT_GT(cr.gimbal_rate_cmd.norm(), 1e-4);
    // A NaN rate is no better than none.
    s.gimbal_rate = (Eigen::VectorXd(4) << 0, NAN, 0, 0).finished();
    accel_loop.compute(s, &sa);
    EXPECT_TRUE(sa.invalid_state);
  }
}

// P2 example 1: L_r constant from t = 0, no target needed; L_p = J times the measured rates.
TEST(TorqueLaw, ConstantRequestsItsTorqueWithoutATarget) {
  for (GimbalLoop loop : {GimbalLoop::kRate, GimbalLoop::kAcceleration}) {
    ControllerParams p = p2_controller(ClusterType::kSgcmg);
    p.targets.clear();
    p.torque_law = TorqueLaw::kConstant;
    p.constant_torque_B = Eigen::Vector3d(0, -0.5, 0.5);
    p.gimbal_loop = loop;
    GcmgController c{p};
    auto s = moving_state(ClusterType::kSgcmg);
    s.step = 0;
    s.t_s = 0.0;
    hil::ControllerStatusData st;
    const auto cmd = c.compute(s, &st);
    ASSERT_FALSE(st.invalid_state);
    EXPECT_EQ(st.torque_request_B, p.constant_torque_B);
    EXPECT_GT(cmd.gimbal_rate_cmd.norm(), 1e-3);
    const GcmgCluster& cl = c.cluster();
    const Eigen::Matrix3Xd R = loop == GimbalLoop::kRate
                                   ? cl.jacobian_B(s.gimbal_angle, 0.0)
                                   : p2_torque_jacobian(cl, s.gimbal_angle, 0.0, s.omega_B);
    EXPECT_LT((st.torque_produced_B - R * s.gimbal_rate).norm(), 1e-14);
    EXPECT_GT(st.torque_produced_B.norm(), 1e-3);
    if (loop == GimbalLoop::kRate) {  // u = A# L_r
      EXPECT_LT((cmd.gimbal_rate_cmd - moore_penrose(R, p.constant_torque_B)).norm(), 1e-12);
    }
  }
}

// P2 eq. 47: lyapunov = pd + (J + I_cmg) omega x omega + I_g (G delta_dot) x omega.
TEST(TorqueLaw, LyapunovAddsTheBodyAndFrameMomentumCrossOmega) {
  for (GimbalLoop loop : {GimbalLoop::kRate, GimbalLoop::kAcceleration}) {
    ControllerParams pd = p2_controller(ClusterType::kSgcmg);
    pd.gimbal_loop = loop;
    ControllerParams ly = pd;
    ly.torque_law = TorqueLaw::kLyapunov;
    GcmgController c_pd{pd}, c_ly{ly};
    const auto s = moving_state(ClusterType::kSgcmg);
    hil::ControllerStatusData st_pd, st_ly;
    c_pd.compute(s, &st_pd);
    c_ly.compute(s, &st_ly);
    const GcmgCluster& cl = c_pd.cluster();
    const Eigen::Vector3d& w = s.omega_B;
    const Eigen::Vector3d h_rest = (p2_J() + inertia_by_hand(cl, s.gimbal_angle, 0.0)) * w +
                                   pd.cluster.gimbal_inertia * cl.gimbal_axes() * s.gimbal_rate;
    const Eigen::Vector3d diff = st_ly.torque_request_B - st_pd.torque_request_B;
    EXPECT_GT(diff.norm(), 1e-3);  // |J w x w| ~ 0.05 N m: visible
    EXPECT_LT((diff - h_rest.cross(w)).norm(), 1e-14) << gimbal_loop_name(loop);
    // Together: the request is T_c + H x omega with H the total momentum (P2 eq. 47).
    const Eigen::Vector3d H = h_rest + cl.momentum_B(s.gimbal_angle, 0.0);
    EXPECT_LT((st_ly.torque_request_B - (st_ly.torque_cmd_B + H.cross(w))).norm(), 1e-14);
  }
}

// P2 eq. 80 live: SDA damps only sigma_3, SR all three, so |b - J u_SDA| <= |b - J u_SR|
// for the same alpha; here at P2 example 1's near-singular start (Table 2).
TEST(ReferenceSteering, SdaCommandAgainstSingularityRobustReference) {
  for (GimbalLoop loop : {GimbalLoop::kRate, GimbalLoop::kAcceleration}) {
    ControllerParams p = p2_controller(ClusterType::kSgcmg, Steering::kSda);
    p.targets.clear();
    p.torque_law = TorqueLaw::kConstant;
    p.constant_torque_B = Eigen::Vector3d(0, -0.5, 0.5);
    p.avoidance.lambda0 = 0.5;  // P2 Table 2
    p.avoidance.mu = 1.0;
    p.gimbal_loop = loop;
    p.has_reference = true;
    p.reference_steering = Steering::kSingularityRobust;
    GcmgController c{p};
    hil::PlantStateData s;
    s.gimbal_angle = deg4(13.5, -13.5, -54.3, 54.3);
    s.gimbal_rate = deg4(5.54, 9.20, 10.82, -1.98);
    s.omega_B = Eigen::Vector3d(0.01, -0.02, 0.015);
    hil::ControllerStatusData st;
    c.compute(s, &st);
    ASSERT_FALSE(st.invalid_state);
    EXPECT_TRUE(st.has_reference);
    const GcmgCluster& cl = c.cluster();
    const Eigen::MatrixXd R = loop == GimbalLoop::kRate
                                  ? Eigen::MatrixXd(cl.jacobian_B(s.gimbal_angle, 0.0))
                                  : Eigen::MatrixXd(p2_torque_jacobian(cl, s.gimbal_angle, 0.0, s.omega_B));
    const Eigen::Vector3d b = p.constant_torque_B;
    SteeringStatus ss;
    const Eigen::VectorXd u_sr = singularity_robust(R, b, p.avoidance, &ss);
    const Eigen::VectorXd u_sda = singular_direction_avoidance(R, b, p.avoidance);
    EXPECT_GT(ss.damping, 0.1);  // near-singular: alpha ~ lambda0
    EXPECT_NEAR(st.damping, ss.damping, 1e-12);
    EXPECT_NEAR(st.reference_error_Nm, (b - R * u_sr).norm(), 1e-12);
    EXPECT_NEAR(st.command_error_Nm, (b - R * u_sda).norm(), 1e-12);
    EXPECT_GT(st.reference_error_Nm, 1e-3);
    EXPECT_LE(st.command_error_Nm, st.reference_error_Nm);
    std::cout << "[reference_steering " << gimbal_loop_name(loop) << "] |b - J u| SDA " << st.command_error_Nm
              << " N m, SR reference " << st.reference_error_Nm << " N m\n";
  }
  // Without reference_steering nothing is reported.
  ControllerParams p = p2_controller(ClusterType::kSgcmg, Steering::kSda);
  GcmgController c{p};
  hil::ControllerStatusData st;
  c.compute(moving_state(ClusterType::kSgcmg), &st);
  EXPECT_FALSE(st.has_reference);
  EXPECT_EQ(st.reference_error_Nm, 0.0);
}
