// Steering laws on any 3 x n Jacobian J (torque = J u): no I/O, no state, never throw.
//
//   Moore-Penrose          u = J# b,  J# = J^T (J J^T)^-1                      (P1 eq. 43)
//   null motion            u += kappa (J# J - I) Gamma e                       (P1 eq. 53)
//   weighted + null motion u = W J^T (J W J^T)^-1 b + rho (J#w J - I) G e      (P1 eq. 24, 26)
//   singularity-robust     u = J^T (J J^T + alpha I)^-1 b = V S_SR# U^T b      (P2 eq. 60, 65-66)
//   singular direction     u = V diag(1/S11, 1/S22, S33/(S33^2 + alpha)) U^T b (P2 eq. 71-72)
//   avoidance parameter    alpha = lambda0 exp(-mu det(J J^T))                 (P2 eq. 61)
//                          alpha = lambda0 exp(-k_sigma sigma33^2),
//                          sigma33 = sqrt(3/N) S33 / h                         (P2 eq. 85-87, docs/design.md#erratum-eq85)
//   saturation             one common factor on the gimbal rates               (P1 eq. 87)
//   stepper                rate clipped on its own, angle kept inside limits   (docs/design.md#erratum-eq87)
// Every law fills a SteeringStatus; a non-finite input gives zero rates and status.invalid.
#pragma once

#include <Eigen/Core>

namespace hil::controller {

/// Diagnostics of one steering solve.
struct SteeringStatus {
  double manipulability = 0.0;  ///< sqrt(det(J J^T)) (P1 eq. 25), J's unit cubed
  double sigma_min = 0.0;       ///< smallest singular value S33 of J, J's unit (N m s)
  double sigma_max = 0.0;       ///< largest singular value S11 of J
  Eigen::Vector3d singular_direction = Eigen::Vector3d::Zero();  ///< u3: left singular vector of S33 (unit)
  double damping = 0.0;         ///< alpha actually added (SR/SDA, MP fallback), J's unit squared
  bool damped_inverse = false;  ///< MP/weighted: J J^T numerically singular, a tiny damping was added
  bool invalid = false;         ///< non-finite J or b, or a non-finite result: zero rates returned
};

/// How alpha of SR/SDA is chosen.
enum class Avoidance {
  kDeterminant,  ///< P2 eq. 61: alpha = lambda0 exp(-mu det(J J^T))
  kSigma,        ///< P2 eq. 85-87: alpha = lambda0 exp(-k_sigma sigma33^2), size-independent
};

/// Avoidance-parameter datasheet (SR and SDA). Defaults: P2 Table 3, cases 1 and 2.
struct AvoidanceParams {
  double lambda0 = 0.1;   ///< alpha_0, (N m s)^2 (P2 Table 3: 0.1; Table 2: 0.5)
  double mu = 1.0;        ///< exponent scale of eq. 61, 1/(N m s)^6 (P2: 1)
  Avoidance rule = Avoidance::kDeterminant;  ///< eq. 61 or eq. 87
  double k_sigma = 10.0;  ///< k_sigma of eq. 87, - (P2 example 2, case 2: 10)
  double h_ref = 1.0;     ///< wheel momentum h_swr of eq. 85, N m s (set from the cluster)
  int n_ref = 4;          ///< number of CMGs N of eq. 85, - (set from the cluster)
};

/// sigma33 = sqrt(3/N) S33 / h (P2 eq. 85 as read in docs/design.md#erratum-eq85), clipped to [0, 1]: extra columns
/// (the GCMG stepper) raise sum S^2 above N h^2 (eq. 83), so eq. 84's bound need not hold.
double sigma33(double s33, const AvoidanceParams& p);
/// alpha of P2 eq. 61 (det = det(J J^T)) or eq. 87 (from s33), per p.rule; >= 0, finite.
double avoidance_alpha(double det_JJt, double s33, const AvoidanceParams& p);

/// J# = J^T (J J^T)^-1 (P1 eq. 43). Only when J J^T is numerically singular
/// (S33 <= 1e-6 S11) a tiny damping 1e-6 S11^2 keeps it finite (status->damped_inverse).
/// Fills manipulability, sigma_min/max, singular_direction. Non-finite J: zeros, invalid.
Eigen::MatrixXd moore_penrose_inverse(const Eigen::MatrixXd& J, SteeringStatus* status = nullptr);
/// u = J# b (P1 eq. 42-43).
Eigen::VectorXd moore_penrose(const Eigen::MatrixXd& J, const Eigen::Vector3d& b,
                              SteeringStatus* status = nullptr);
/// Null motion kappa (J# J - I) diag(gamma) e (P1 eq. 53; eq. 26 with rho, G): moves only
/// inside null(J) when J# is an exact right inverse, so J times it is zero.
Eigen::VectorXd null_motion(const Eigen::MatrixXd& J, const Eigen::MatrixXd& J_pinv, double kappa,
                            const Eigen::VectorXd& gamma, const Eigen::VectorXd& e);
/// u = J# b + kappa (J# J - I) diag(gamma) e with the Moore-Penrose J# (P1 eq. 53).
Eigen::VectorXd moore_penrose_null_motion(const Eigen::MatrixXd& J, const Eigen::Vector3d& b,
                                          double kappa, const Eigen::VectorXd& gamma,
                                          const Eigen::VectorXd& e, SteeringStatus* status = nullptr);

/// Weighted inverse W J^T (J W J^T)^-1, W = diag(w) > 0 (P1 eq. 24). Same fallback as MP.
Eigen::MatrixXd weighted_inverse(const Eigen::MatrixXd& J, const Eigen::VectorXd& w,
                                 SteeringStatus* status = nullptr);

/// Singularity-robust u = V S_SR# U^T b, S_SR# = diag(S/(S^2 + alpha)) (P2 eq. 60, 65-66).
Eigen::VectorXd singularity_robust(const Eigen::MatrixXd& J, const Eigen::Vector3d& b,
                                   const AvoidanceParams& p, SteeringStatus* status = nullptr);
/// Singular direction avoidance u = V S_SDA# U^T b (P2 eq. 71-72): only the smallest
/// singular value is damped. If S22 is numerically zero as well (rank 1), it is damped too
/// so the result stays finite.
Eigen::VectorXd singular_direction_avoidance(const Eigen::MatrixXd& J, const Eigen::Vector3d& b,
                                             const AvoidanceParams& p, SteeringStatus* status = nullptr);

/// P1 eq. 87: if max|rates| > limit, scales all by limit / max|rates|. Returns true if scaled.
bool saturate_common(Eigen::VectorXd& rates, double limit);

/// Result of limit_stepper().
struct StepperLimit {
  double rate = 0.0;           ///< rate to command, rad/s
  bool rate_saturated = false; ///< clipped to +-rate_max
  bool angle_limited = false;  ///< reduced so that theta + rate dt stays inside [min, max]
};
/// Stepper rate clipped on its own to rate_max, then reduced so that the next angle
/// theta + rate dt does not cross [angle_min, angle_max] (docs/design.md#erratum-eq87, P1 Table 1).
StepperLimit limit_stepper(double rate, double theta, double dt, double rate_max, double angle_min,
                           double angle_max);

}  // namespace hil::controller
