// GCMG cluster geometry and Jacobians (P1 section 2.2: a pyramid of N single-gimbal
// CMGs on a stepper that rotates the whole pyramid about body z).
//
// Frames: the cluster frame C is the pyramid frame; it is rotated from the body frame
// B by theta_z about the common z axis (P1 eq. 32), so v_B = Rz(theta_z) v_C.
// Gimbal i (phi_i = 2 pi i / N, i = 0..N-1; P1: 0, 90, 180, 270 deg):
//   gimbal axis   g_i      = [sin b cos phi_i, sin b sin phi_i, cos b]
//   spin at 0     s0_i     = [-sin phi_i, cos phi_i, 0]
//   spin axis     s_i(d)   = cos d s0_i + sin d (g_i x s0_i)
//   momentum      h_i      = h_f s_i                      (P1 eq. 30)
//   Jacobian col  A_i      = dh_i/dd = h_f (g_i x s_i)     (P1 eq. 75, times h_f)
// No I/O, no DDS; only loadClusterParams() touches the configuration reader.
#pragma once

#include "hil/config/config.hpp"
#include "hil/core/attitude.hpp"

#include <Eigen/Core>

namespace hil::core {

/// Cluster datasheet. Defaults are P1 Table 1 (with the J_s erratum of DESIGN.md).
struct ClusterParams {
  int count = 4;                          ///< number of SGCMGs N in the pyramid, - (P1: 4)
  double skew_angle = 54.73 * att::kDeg;  ///< pyramid skew angle beta, rad (P1 Table 1: 54.73 deg)
  double wheel_inertia = 9.5e-4;          ///< flywheel spin inertia J_s, kg m^2 (erratum: Table 1 prints 9.5e-5)
  double wheel_speed = 1047.2;            ///< flywheel spin rate Omega, rad/s (10000 rpm, constant)
  double stepper_inertia = 38e-4;         ///< cluster inertia about the stepper axis J_cmg_zz, kg m^2

  /// Flywheel momentum h_f = J_s Omega, N m s (P1 eq. 31).
  double wheel_momentum() const { return wheel_inertia * wheel_speed; }
};

/// Throws std::invalid_argument naming the field and the number if `p` is unusable
/// (count outside [3, kMaxCmgs], skew angle outside (0, 90) deg, non-positive or
/// non-finite inertias/speed). `where` prefixes the message (e.g. "GcmgPlant").
void validate(const ClusterParams& p, const char* where);

/// Reads section `cluster` of a scenario (keys: type (gcmg only), count (4),
/// skew_angle_deg, wheel_inertia_kgm2, wheel_speed_rad_s, stepper_inertia_kgm2).
/// Problems are recorded on the document (Document::finish() throws them).
ClusterParams loadClusterParams(const hil::config::Node& root);

/// Rotation of the cluster frame into the body frame by theta_z about z (P1 eq. 32).
Eigen::Matrix3d Rz(double theta_z);
/// dRz/dtheta_z.
Eigen::Matrix3d dRz(double theta_z);
/// Manipulability sqrt(det(J J^T)) of a 3 x n Jacobian (P1 eq. 25); 0 if det <= 0.
double manipulability(const Eigen::MatrixXd& jac);

/// Geometry of one cluster; cheap to query, immutable after construction.
class GcmgCluster {
 public:
  /// Throws std::invalid_argument (see validate()).
  explicit GcmgCluster(const ClusterParams& p);

  const ClusterParams& params() const { return p_; }
  int count() const { return p_.count; }
  /// h_f = J_s Omega, N m s.
  double h_f() const { return h_f_; }
  /// Gimbal axes g_i as columns, cluster frame (3 x N).
  const Eigen::Matrix3Xd& gimbal_axes() const { return g_; }
  /// Spin axes at delta = 0 as columns, cluster frame (3 x N).
  const Eigen::Matrix3Xd& spin_axes0() const { return s0_; }

  /// Spin axes s_i(delta) as columns, cluster frame (3 x N).
  Eigen::Matrix3Xd spin_axes(const Eigen::VectorXd& delta) const;
  /// Cluster momentum h(delta) in the cluster frame, N m s (P1 eq. 30).
  Eigen::Vector3d momentum(const Eigen::VectorXd& delta) const;
  /// Gimbal Jacobian A(delta) = dh/ddelta in the cluster frame, N m s (P1 eq. 75 times h_f).
  Eigen::Matrix3Xd jacobian(const Eigen::VectorXd& delta) const;

  /// h_cmg = Rz h, body frame, N m s (first term of P1 eq. 32).
  Eigen::Vector3d momentum_B(const Eigen::VectorXd& delta, double theta_z) const;
  /// Rotated gimbal Jacobian Rz A, body frame (P1 eq. 36).
  Eigen::Matrix3Xd jacobian_B(const Eigen::VectorXd& delta, double theta_z) const;
  /// Stepper column D = dRz/dtheta_z h (P1 eq. 37).
  Eigen::Vector3d stepper_column(const Eigen::VectorXd& delta, double theta_z) const;
  /// Gyroscopic stepper column M = J_zz [omega_y, -omega_x, 0] = omega x J_zz e_z (P1 eq. 39).
  Eigen::Vector3d stepper_gyro_column(const Eigen::Vector3d& omega_B) const;
  /// Full Jacobian R = [Rz A, D + M], 3 x (N+1) (P1 eq. 38).
  Eigen::MatrixXd full_jacobian(const Eigen::VectorXd& delta, double theta_z,
                                const Eigen::Vector3d& omega_B) const;
  /// h_GCMG = Rz h + J_zz theta_z_dot e_z, body frame, N m s (P1 eq. 32).
  Eigen::Vector3d h_cluster_B(const Eigen::VectorXd& delta, double theta_z,
                              double theta_z_dot) const;

 private:
  ClusterParams p_;
  double h_f_ = 0.0;
  Eigen::Matrix3Xd g_;   // gimbal axes
  Eigen::Matrix3Xd s0_;  // spin axes at delta = 0
  Eigen::Matrix3Xd t0_;  // g x s0
};

}  // namespace hil::core
