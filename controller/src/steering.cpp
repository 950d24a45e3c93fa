#include "hil/controller/steering.hpp"

#include "hil/core/cluster.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace hil::controller {

namespace {

// Relative size below which a singular value counts as zero (MP fallback, SDA rank 1).
constexpr double kTiny = 1e-6;

bool finite_input(const Eigen::MatrixXd& J, SteeringStatus* st) {
  if (J.rows() == 3 && J.cols() >= 1 && J.allFinite()) return true;
  if (st) *st = SteeringStatus{}, st->invalid = true;
  return false;
}

// Singular values and the singular direction into the status (one SVD, full U).
void fill_svd(const Eigen::MatrixXd& J, const Eigen::JacobiSVD<Eigen::MatrixXd>& svd,
              SteeringStatus* st) {
  if (!st) return;
  const Eigen::VectorXd& sv = svd.singularValues();
  st->sigma_max = sv[0];
  // Fewer than 3 columns: the third singular value is zero (rank < 3).
  st->sigma_min = sv.size() == 3 ? sv[2] : 0.0;
  st->singular_direction = svd.matrixU().col(2);
  st->manipulability = core::manipulability(J);
}

Eigen::VectorXd zeros_invalid(Eigen::Index n, SteeringStatus* st) {
  if (st) st->invalid = true;
  return Eigen::VectorXd::Zero(n);
}

// u = V diag(f_i(S_i)) U^T b over the k = min(3, n) singular values.
template <class F>
Eigen::VectorXd svd_solve(const Eigen::JacobiSVD<Eigen::MatrixXd>& svd, const Eigen::Vector3d& b, F f) {
  const Eigen::VectorXd& sv = svd.singularValues();
  const Eigen::Index k = sv.size();
  const Eigen::VectorXd c = svd.matrixU().transpose() * b;
  Eigen::VectorXd w(k);
  for (Eigen::Index i = 0; i < k; ++i) w[i] = f(i, sv[i]) * c[i];
  return svd.matrixV().leftCols(k) * w;
}

// S / (S^2 + alpha) with 0 at S = alpha = 0 (P2 eq. 66, 72).
double damped_reciprocal(double s, double alpha) {
  const double d = s * s + alpha;
  return d > 0.0 ? s / d : 0.0;
}

}  // namespace

double sigma33(double s33, const AvoidanceParams& p) {
  if (!(p.h_ref > 0.0) || p.n_ref < 1 || !std::isfinite(s33)) return 0.0;
  const double s = std::sqrt(3.0 / p.n_ref) * s33 / p.h_ref;
  return std::clamp(s, 0.0, 1.0);
}

double avoidance_alpha(double det_JJt, double s33, const AvoidanceParams& p) {
  double a = 0.0;
  if (p.rule == Avoidance::kDeterminant) {
    a = p.lambda0 * std::exp(-p.mu * std::max(0.0, det_JJt));  // P2 eq. 61
  } else {
    const double s = sigma33(s33, p);
    a = p.lambda0 * std::exp(-p.k_sigma * s * s);  // P2 eq. 87
  }
  return std::isfinite(a) && a > 0.0 ? a : 0.0;
}

Eigen::MatrixXd moore_penrose_inverse(const Eigen::MatrixXd& J, SteeringStatus* st) {
  if (!finite_input(J, st)) return Eigen::MatrixXd::Zero(J.cols(), J.rows());
  if (st) *st = SteeringStatus{};
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullU);
  fill_svd(J, svd, st);
  const Eigen::VectorXd& sv = svd.singularValues();
  const double smax = sv[0];
  const double smin = sv.size() == 3 ? sv[2] : 0.0;
  // R# = R^T (R R^T)^-1 (P1 eq. 43). Only when R R^T is numerically singular a tiny
  // damping keeps the rates finite (they are then bounded by eq. 87).
  Eigen::Matrix3d JJt = J * J.transpose();
  if (!(smin > kTiny * smax)) {
    const double lambda = smax > 0.0 ? kTiny * smax * smax : 1e-300;
    JJt += lambda * Eigen::Matrix3d::Identity();
    if (st) st->damped_inverse = true, st->damping = lambda;
  }
  Eigen::MatrixXd Jp = J.transpose() * JJt.ldlt().solve(Eigen::Matrix3d::Identity());
  if (!Jp.allFinite()) {
    if (st) st->invalid = true;
    return Eigen::MatrixXd::Zero(J.cols(), 3);
  }
  return Jp;
}

Eigen::VectorXd moore_penrose(const Eigen::MatrixXd& J, const Eigen::Vector3d& b, SteeringStatus* st) {
  SteeringStatus local;
  SteeringStatus* s = st ? st : &local;
  const Eigen::MatrixXd Jp = moore_penrose_inverse(J, s);
  if (s->invalid || !b.allFinite()) return zeros_invalid(J.cols(), s);
  return Jp * b;
}

Eigen::VectorXd null_motion(const Eigen::MatrixXd& J, const Eigen::MatrixXd& J_pinv, double kappa,
                            const Eigen::VectorXd& gamma, const Eigen::VectorXd& e) {
  const Eigen::Index n = J.cols();
  if (J_pinv.rows() != n || J_pinv.cols() != J.rows() || gamma.size() != n || e.size() != n)
    return Eigen::VectorXd::Zero(n);
  const Eigen::MatrixXd P = J_pinv * J - Eigen::MatrixXd::Identity(n, n);
  return kappa * (P * (gamma.asDiagonal() * e));
}

Eigen::VectorXd moore_penrose_null_motion(const Eigen::MatrixXd& J, const Eigen::Vector3d& b,
                                          double kappa, const Eigen::VectorXd& gamma,
                                          const Eigen::VectorXd& e, SteeringStatus* st) {
  SteeringStatus local;
  SteeringStatus* s = st ? st : &local;
  const Eigen::MatrixXd Jp = moore_penrose_inverse(J, s);
  if (s->invalid || !b.allFinite() || !e.allFinite() || !gamma.allFinite() || !std::isfinite(kappa))
    return zeros_invalid(J.cols(), s);
  Eigen::VectorXd u = Jp * b;
  u += null_motion(J, Jp, kappa, gamma, e);  // P1 eq. 53
  if (!u.allFinite()) return zeros_invalid(J.cols(), s);
  return u;
}

Eigen::MatrixXd weighted_inverse(const Eigen::MatrixXd& J, const Eigen::VectorXd& w, SteeringStatus* st) {
  if (!finite_input(J, st) || w.size() != J.cols() || !w.allFinite() || (w.array() <= 0.0).any()) {
    if (st) st->invalid = true;
    return Eigen::MatrixXd::Zero(J.cols(), J.rows());
  }
  if (st) *st = SteeringStatus{};
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullU);
  fill_svd(J, svd, st);
  // R# = W R^T (R W R^T)^-1 (P1 eq. 24). J W J^T is symmetric positive semi-definite; the
  // same relative fallback as MP applies to its eigenvalues (the squares of J W^1/2's).
  const Eigen::MatrixXd WJt = w.asDiagonal() * J.transpose();
  Eigen::Matrix3d M = J * WJt;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(M, Eigen::EigenvaluesOnly);
  const double emax = eig.eigenvalues()[2], emin = eig.eigenvalues()[0];
  if (!(emin > kTiny * kTiny * emax)) {
    const double lambda = emax > 0.0 ? kTiny * kTiny * emax : 1e-300;
    M += lambda * Eigen::Matrix3d::Identity();
    if (st) st->damped_inverse = true, st->damping = lambda;
  }
  Eigen::MatrixXd Jp = WJt * M.ldlt().solve(Eigen::Matrix3d::Identity());
  if (!Jp.allFinite()) {
    if (st) st->invalid = true;
    return Eigen::MatrixXd::Zero(J.cols(), 3);
  }
  return Jp;
}

namespace {

// SR and SDA share everything but the damped reciprocal of each singular value:
// the SVD of J, the avoidance parameter from det(J J^T) (P2 eq. 67) and sigma_min,
// and the status. `recip(i, s_i, alpha, s_max)` gives the reciprocal used for s_i.
template <class Recip>
Eigen::VectorXd avoidance_solve(const Eigen::MatrixXd& J, const Eigen::Vector3d& b, const AvoidanceParams& p,
                                SteeringStatus* st, Recip recip) {
  SteeringStatus local;
  SteeringStatus* s = st ? st : &local;
  if (!finite_input(J, s) || !b.allFinite()) return zeros_invalid(J.cols(), s);
  *s = SteeringStatus{};
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullU | Eigen::ComputeThinV);
  fill_svd(J, svd, s);
  const Eigen::VectorXd& sv = svd.singularValues();
  const double det = sv.size() == 3 ? std::pow(sv[0] * sv[1] * sv[2], 2) : 0.0;  // P2 eq. 67
  const double alpha = avoidance_alpha(det, s->sigma_min, p);
  s->damping = alpha;
  const double smax = sv.size() > 0 ? sv[0] : 0.0;
  Eigen::VectorXd u = svd_solve(svd, b, [&](Eigen::Index i, double si) { return recip(i, si, alpha, smax); });
  if (!u.allFinite()) return zeros_invalid(J.cols(), s);
  return u;
}

}  // namespace

Eigen::VectorXd singularity_robust(const Eigen::MatrixXd& J, const Eigen::Vector3d& b,
                                   const AvoidanceParams& p, SteeringStatus* st) {
  // P2 eq. 65-66: every singular value is damped.
  return avoidance_solve(J, b, p, st, [](Eigen::Index, double si, double alpha, double) {
    return damped_reciprocal(si, alpha);
  });
}

Eigen::VectorXd singular_direction_avoidance(const Eigen::MatrixXd& J, const Eigen::Vector3d& b,
                                             const AvoidanceParams& p, SteeringStatus* st) {
  // P2 eq. 72: 1/S11, 1/S22 untouched; S33/(S33^2 + alpha). A numerically zero S22 (rank 1)
  // is damped the same way so that the rates stay finite.
  return avoidance_solve(J, b, p, st, [](Eigen::Index i, double si, double alpha, double smax) {
    if (i >= 2 || !(si > kTiny * smax)) return damped_reciprocal(si, alpha);
    return 1.0 / si;
  });
}

bool saturate_common(Eigen::VectorXd& rates, double limit) {
  if (rates.size() == 0) return false;
  const double m = rates.cwiseAbs().maxCoeff();
  if (!(m > limit)) return false;
  rates *= limit / m;  // P1 eq. 87: one factor keeps the torque direction
  return true;
}

StepperLimit limit_stepper(double rate, double theta, double dt, double rate_max, double angle_min,
                           double angle_max) {
  StepperLimit r;
  r.rate = rate;
  if (std::abs(r.rate) > rate_max) {
    r.rate = std::copysign(rate_max, r.rate);
    r.rate_saturated = true;
  }
  const double next = theta + r.rate * dt;
  if (r.rate > 0.0 && next > angle_max) {
    r.rate = std::max(0.0, (angle_max - theta) / dt);
    r.angle_limited = true;
  } else if (r.rate < 0.0 && next < angle_min) {
    r.rate = std::min(0.0, (angle_min - theta) / dt);
    r.angle_limited = true;
  }
  return r;
}

}  // namespace hil::controller
