// Ford & Hall (2000) examples 1 and 2 (P2 Tables 1-3) with the steering-law library.
//
// Model: P2's 4-CMG pyramid (the same geometry as P1, docs/design.md#erratum-p2-geometry), h_swr = 1.8 N m s,
// D = -A_t diag(h_swr) = dh/ddelta (P2 eq. 81: the omega terms of eq. 54 are seven orders
// smaller), acceleration steering delta_ddot = K_delta (D# L_r - delta_dot) (P2 eq. 56) with the
// gimbal torque of eq. 57 realised exactly (ideal gimbal drive), produced torque L_p = D delta_dot
// (P2 eq. 73). Example 1 has a constant L_r and no attitude loop; example 2 adds the rigid body
// (I of Table 1) and P2's Lyapunov law L_r = k q_err_v + K omega + h x omega (P2 eq. 47).
// Semi-implicit Euler at dt = 1 ms (example 1) and 10 ms (example 2).
// P2 prints no numbers: its claims are inequalities, which is what is checked.
#include "hil/controller/steering.hpp"
#include "hil/core/attitude.hpp"
#include "hil/core/cluster.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <functional>
#include <iostream>
#include <vector>

using hil::att::kDeg;
using namespace hil::controller;

namespace {

hil::core::GcmgCluster p2_cluster() {
  hil::core::ClusterParams p;
  p.type = hil::core::ClusterType::kSgcmg;
  p.skew_angle = 54.74 * kDeg;  // P2 Table 1
  p.wheel_inertia = 0.05;       // I_sw
  p.wheel_speed = 1.8 / 0.05;   // h_swr = 1.8 N m s
  return hil::core::GcmgCluster(p);
}

AvoidanceParams p2_avoidance(Avoidance rule, double alpha0) {
  AvoidanceParams a;
  a.lambda0 = alpha0;
  a.mu = 1.0;
  a.rule = rule;
  a.k_sigma = 10.0;
  a.h_ref = 1.8;
  a.n_ref = 4;
  return a;
}

using Law = std::function<Eigen::VectorXd(const Eigen::MatrixXd&, const Eigen::Vector3d&, SteeringStatus*)>;

Law sr(const AvoidanceParams& a) {
  return [a](const Eigen::MatrixXd& D, const Eigen::Vector3d& L, SteeringStatus* st) {
    return singularity_robust(D, L, a, st);
  };
}
Law sda(const AvoidanceParams& a) {
  return [a](const Eigen::MatrixXd& D, const Eigen::Vector3d& L, SteeringStatus* st) {
    return singular_direction_avoidance(D, L, a, st);
  };
}

struct Sample1 {
  double t;
  Eigen::Vector3d err;  // L_r - L_p
  Eigen::Vector3d u3;   // singular direction of D at t
};

// Example 1 (P2 Table 2): constant L_r = [0, -0.5, 0.5] N m from a near-singular start.
std::vector<Sample1> example1(const Law& law, double t_end) {
  const auto c = p2_cluster();
  Eigen::VectorXd d = (Eigen::VectorXd(4) << 13.5, -13.5, -54.3, 54.3).finished() * kDeg;
  Eigen::VectorXd dd = (Eigen::VectorXd(4) << 5.54, 9.20, 10.82, -1.98).finished() * kDeg;
  const Eigen::Vector3d Lr(0, -0.5, 0.5);
  // "a set of gimbal rates that are providing the desired torque": Table 2's rates are rounded
  // to 0.01 deg/s; the smallest correction that makes D delta_dot_0 = L_r exact is added.
  dd += moore_penrose(c.jacobian(d), Lr - c.jacobian(d) * dd);
  const double Kd = 100.0, dt = 1e-3;
  std::vector<Sample1> out;
  for (int k = 0; k * dt <= t_end + 1e-12; ++k) {
    const Eigen::MatrixXd D = c.jacobian(d);
    SteeringStatus st;
    const Eigen::VectorXd dd_des = law(D, Lr, &st);
    out.push_back({k * dt, Lr - D * dd, st.singular_direction});
    dd += dt * Kd * (dd_des - dd);  // P2 eq. 56
    d += dt * dd;
  }
  return out;
}

// Example 2 (P2 Table 3): rest-to-rest reorientation from the singular delta = [-90, 0, 90, 0].
std::vector<Eigen::Vector3d> example2(const Law& law, double t_end, Eigen::Vector4d* q_end = nullptr) {
  const auto c = p2_cluster();
  const Eigen::Matrix3d I = Eigen::Vector3d(86.2, 85.1, 113.6).asDiagonal();
  Eigen::VectorXd d = (Eigen::VectorXd(4) << -90, 0, 90, 0).finished() * kDeg;
  Eigen::VectorXd dd = Eigen::VectorXd::Zero(4);
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  Eigen::Vector4d q(0.5, 0.5, 0.5, 0.5);
  const Eigen::Vector4d qf(0, 0, 0, 1);
  const double k = 1.0, K = 1.0, Kd = 1.0, dt = 0.01;
  std::vector<Eigen::Vector3d> Lp;
  for (int n = 0; n * dt <= t_end + 1e-12; ++n) {
    const Eigen::MatrixXd D = c.jacobian(d);
    const Eigen::Vector3d h = c.momentum(d);
    const Eigen::Vector3d qe = hil::att::error(qf, q).tail<3>();
    const Eigen::Vector3d Lr = k * qe + K * w + h.cross(w);  // P2 eq. 47 (omega_f = 0)
    const Eigen::VectorXd dd_des = law(D, Lr, nullptr);
    const Eigen::Vector3d L = D * dd;  // produced torque (the cluster's h_dot)
    Lp.push_back(L);
    // The body receives -L_p (docs/design.md#erratum-torque-sign): I w_dot = -L_p - w x (I w + h).
    w += dt * I.ldlt().solve(-L - w.cross(I * w + h));
    q = hil::att::propagate_exp(q, w, dt);
    dd += dt * Kd * (dd_des - dd);  // P2 eq. 56
    d += dt * dd;
  }
  if (q_end) *q_end = q;
  return Lp;
}

double total_variation(const std::vector<Eigen::Vector3d>& x) {
  double tv = 0.0;
  for (std::size_t i = 1; i < x.size(); ++i) tv += (x[i] - x[i - 1]).norm();
  return tv;
}

}  // namespace

TEST(P2Example1, TheStartIsNearTheSingularityAlong111AndTheRatesGiveTheTorque) {
  const auto c = p2_cluster();
  const Eigen::VectorXd d = (Eigen::VectorXd(4) << 13.5, -13.5, -54.3, 54.3).finished() * kDeg;
  const Eigen::VectorXd dd = (Eigen::VectorXd(4) << 5.54, 9.20, 10.82, -1.98).finished() * kDeg;
  SteeringStatus st;
  moore_penrose_inverse(c.jacobian(d), &st);
  EXPECT_LT(st.sigma_min, 0.01 * st.sigma_max);
  EXPECT_GT(std::abs(st.singular_direction.dot(Eigen::Vector3d(1, 1, 1).normalized())), 0.999);
  // docs/design.md#erratum-p2-geometry: D delta_dot_0 = L_r (Table 2's rates are rounded to 0.01 deg/s).
  EXPECT_LT((c.jacobian(d) * dd - Eigen::Vector3d(0, -0.5, 0.5)).norm(), 0.01);
}

TEST(P2Example1, SdaTorqueErrorNeverExceedsSrsEq80) {
  const auto a = p2_avoidance(Avoidance::kDeterminant, 0.5);  // P2 Table 2: alpha_0 = 0.5, eq. 61
  // Eq. 80 is an inequality between the two laws for the same D and L_r: along both runs,
  // at every step, the commanded rates of SDA miss L_r by no more than SR's.
  for (const Law& driver : {sr(a), sda(a)}) {
    const auto c = p2_cluster();
    Eigen::VectorXd d = (Eigen::VectorXd(4) << 13.5, -13.5, -54.3, 54.3).finished() * kDeg;
    const Eigen::Vector3d Lr(0, -0.5, 0.5);
    Eigen::VectorXd dd = (Eigen::VectorXd(4) << 5.54, 9.20, 10.82, -1.98).finished() * kDeg;
    for (int k = 0; k < 2000; ++k) {
      const Eigen::MatrixXd D = c.jacobian(d);
      const double e_sr = (Lr - D * singularity_robust(D, Lr, a)).norm();
      const double e_sda = (Lr - D * singular_direction_avoidance(D, Lr, a)).norm();
      ASSERT_LE(e_sda, e_sr * (1 + 1e-12)) << "step " << k;
      dd += 1e-3 * 100.0 * (driver(D, Lr, nullptr) - dd);
      d += 1e-3 * dd;
    }
  }
  // The produced torques of the two runs (P2 Fig. 3): during the passage through the
  // singularity (first second) SDA's error stays below SR's. Later both sit at the residual
  // of the gimbal-rate lag (P2: "reduced by increasing K_delta"), where they may cross.
  const auto r_sr = example1(sr(a), 1.0), r_sda = example1(sda(a), 1.0);
  ASSERT_EQ(r_sr.size(), r_sda.size());
  double max_sr = 0.0, worst_ratio = 0.0;
  for (std::size_t i = 0; i < r_sr.size(); ++i) {
    const double e_sr = r_sr[i].err.norm(), e_sda = r_sda[i].err.norm();
    max_sr = std::max(max_sr, e_sr);
    if (e_sr > 0) worst_ratio = std::max(worst_ratio, e_sda / e_sr);
    EXPECT_LE(e_sda, e_sr + 1e-12) << "t = " << r_sr[i].t;
  }
  std::cout << "P2 example 1: max |L_r - L_p| SR " << max_sr << " N m, worst SDA/SR over 1 s " << worst_ratio << "\n";
  EXPECT_GT(max_sr, 0.01);  // SR's distortion is real (P2 eq. 76)
}

TEST(P2Example1, SdaErrorOrthogonalToTheSingularDirectionIsBelowOnePercentOfSrsEarly) {
  const auto a = p2_avoidance(Avoidance::kDeterminant, 0.5);
  const auto r_sr = example1(sr(a), 0.2), r_sda = example1(sda(a), 0.2);
  // "Early": the first 0.1 s, while the gimbals are still near the singular configuration.
  double worst = 0.0;
  for (std::size_t i = 1; i < r_sr.size() && r_sr[i].t <= 0.1 + 1e-12; ++i) {
    const auto plane = [](const Sample1& s) { return (s.err - s.u3 * s.u3.dot(s.err)).norm(); };
    const double p_sr = plane(r_sr[i]), p_sda = plane(r_sda[i]);
    ASSERT_GT(p_sr, 1e-3) << "t = " << r_sr[i].t;
    worst = std::max(worst, p_sda / p_sr);
    EXPECT_LT(p_sda, 0.01 * p_sr) << "t = " << r_sr[i].t;
  }
  std::cout << "P2 example 1: worst in-plane SDA/SR error ratio over 0.1 s " << worst << "\n";
}

TEST(P2Example2, Eq87GivesASmootherProducedTorqueThanEq61) {
  // Cases 1 and 2 of P2 Table 3: SDA, alpha_0 = 0.1, eq. 61 vs eq. 87 with k_sigma = 10.
  Eigen::Vector4d q1, q2;
  const auto l61 = example2(sda(p2_avoidance(Avoidance::kDeterminant, 0.1)), 50.0, &q1);
  const auto l87 = example2(sda(p2_avoidance(Avoidance::kSigma, 0.1)), 50.0, &q2);
  const double tv61 = total_variation(l61), tv87 = total_variation(l87);
  std::cout << "P2 example 2: total variation of L_p, eq. 61 " << tv61 << " N m, eq. 87 " << tv87 << " N m\n";
  EXPECT_LT(tv87, tv61);
  const Eigen::Vector4d qf(0, 0, 0, 1);
  const auto angle_deg = [&](const Eigen::Vector4d& q) { return 2 * std::acos(std::min(1.0, std::abs(qf.dot(q)))) / kDeg; };
  std::cout << "P2 example 2: attitude error at 50 s, eq. 61 " << angle_deg(q1) << " deg, eq. 87 " << angle_deg(q2)
            << " deg (120 deg at the start)\n";
  // Not "complete" but "nearly identical at the 50-s point" (P2), and well on the way.
  EXPECT_LT(std::abs(angle_deg(q1) - angle_deg(q2)), 1.0);
  EXPECT_LT(angle_deg(q1), 30.0);
  EXPECT_LT(angle_deg(q2), 30.0);
  for (const auto& l : l61) ASSERT_TRUE(l.allFinite());
  for (const auto& l : l87) ASSERT_TRUE(l.allFinite());
}
