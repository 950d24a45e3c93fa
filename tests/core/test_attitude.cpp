// Quaternion helpers (P1 eq. 16, 18, 86) and 3-2-1 Euler angles.
#include "hil/core/attitude.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <random>

using hil::att::Quat;
using hil::att::kDeg;

namespace {

Quat vq(const Eigen::Vector3d& v) { return Quat(0, v.x(), v.y(), v.z()); }

Eigen::Vector3d rotate(const Quat& q, const Eigen::Vector3d& v) {
  return hil::att::multiply(hil::att::multiply(q, vq(v)), hil::att::conjugate(q)).tail<3>();
}

Quat random_quat(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  return hil::att::normalized(Quat(n(rng), n(rng), n(rng), n(rng)));
}

}  // namespace

TEST(Attitude, HamiltonProductMatchesEigen) {
  std::mt19937 rng(1);
  for (int i = 0; i < 20; ++i) {
    const Quat a = random_quat(rng), b = random_quat(rng);
    const Eigen::Quaterniond ea(a[0], a[1], a[2], a[3]), eb(b[0], b[1], b[2], b[3]);
    const Eigen::Quaterniond ec = ea * eb;
    const Quat c = hil::att::multiply(a, b);
    EXPECT_NEAR(c[0], ec.w(), 1e-14);
    EXPECT_NEAR(c[1], ec.x(), 1e-14);
    EXPECT_NEAR(c[2], ec.y(), 1e-14);
    EXPECT_NEAR(c[3], ec.z(), 1e-14);
  }
}

TEST(Attitude, ConjugateIsInverseAndErrorOfEqualIsIdentity) {
  std::mt19937 rng(2);
  const Quat q = random_quat(rng);
  EXPECT_LT((hil::att::multiply(q, hil::att::conjugate(q)) - Quat(1, 0, 0, 0)).norm(), 1e-15);
  EXPECT_LT((hil::att::error(q, 3.0 * q) - Quat(1, 0, 0, 0)).norm(), 1e-15);  // normalises first
  EXPECT_EQ(hil::att::normalized(Quat::Zero()), Quat(1, 0, 0, 0));
}

TEST(Attitude, DcmMapsBodyToInertialLikeTheQuaternion) {
  std::mt19937 rng(3);
  const Quat q = random_quat(rng);
  const Eigen::Vector3d v(0.3, -1.2, 2.0);
  EXPECT_LT((hil::att::body_to_inertial(q) * v - rotate(q, v)).norm(), 1e-14);
}

TEST(Attitude, ExponentialMapIsExactForConstantRate) {
  // P1 eq. 86 composes exactly: n steps of dt equal one rotation by |w| n dt.
  const Eigen::Vector3d w(0.2, -0.5, 0.9);
  Quat q(1, 0, 0, 0);
  for (int i = 0; i < 100; ++i) q = hil::att::propagate_exp(q, w, 0.01);
  const Quat ref = hil::att::from_axis_angle(w, w.norm() * 1.0);
  EXPECT_LT((q - ref).norm(), 1e-13);
  EXPECT_EQ(hil::att::propagate_exp(q, Eigen::Vector3d::Zero(), 0.01), q);
}

TEST(Attitude, DerivativeIsHalfQTimesOmega) {
  // q_dot = 1/2 q (x) [0, w] (P1 eq. 16): finite difference of the exact map.
  std::mt19937 rng(4);
  const Quat q = random_quat(rng);
  const Eigen::Vector3d w(0.4, 0.1, -0.7);
  const double h = 1e-6;
  const Quat fd = (hil::att::propagate_exp(q, w, h) - hil::att::propagate_exp(q, w, -h)) / (2 * h);
  EXPECT_LT((fd - hil::att::derivative(q, w)).norm(), 1e-9);
}

TEST(Attitude, Euler321RoundTrip) {
  // q = qz(yaw) (x) qy(pitch) (x) qx(roll) is the 3-2-1 set.
  const double r = -70 * kDeg, p = 20 * kDeg, y = 130 * kDeg;
  const Quat q = hil::att::multiply(
      hil::att::from_axis_angle(Eigen::Vector3d::UnitZ(), y),
      hil::att::multiply(hil::att::from_axis_angle(Eigen::Vector3d::UnitY(), p),
                         hil::att::from_axis_angle(Eigen::Vector3d::UnitX(), r)));
  const Eigen::Vector3d e = hil::att::euler321(q);
  EXPECT_NEAR(e[0], r, 1e-12);
  EXPECT_NEAR(e[1], p, 1e-12);
  EXPECT_NEAR(e[2], y, 1e-12);
  // P1's target: -90 deg roll is q_des = [cos(-45 deg), sin(-45 deg), 0, 0].
  const Quat qd = hil::att::from_axis_angle(Eigen::Vector3d::UnitX(), -90 * kDeg);
  EXPECT_NEAR(qd[0], std::cos(-45 * kDeg), 1e-15);
  EXPECT_NEAR(qd[1], std::sin(-45 * kDeg), 1e-15);
  EXPECT_NEAR(hil::att::euler321(qd)[0], -90 * kDeg, 1e-12);
}

TEST(Attitude, SkewIsCrossProduct) {
  const Eigen::Vector3d a(1, -2, 3), b(0.5, 4, -1);
  EXPECT_LT((hil::att::skew(a) * b - a.cross(b)).norm(), 1e-15);
}
