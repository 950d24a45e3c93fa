// CMG cluster geometry and Jacobians: N single-gimbal CMGs (3..16) with constant-speed
// (GCMG, SGCMG) or variable-speed (VSCMG) wheels; the GCMG rides on a stepper that
// rotates the whole cluster about body z (P1 section 2.2).
//
// Frames: the cluster frame C is the pyramid frame; it is rotated from the body frame
// B by theta_z about the common z axis (P1 eq. 32), so v_B = Rz(theta_z) v_C (theta_z = 0
// without a stepper). Gimbal i, pyramid (phi_i = 2 pi i / N, i = 0..N-1; P1: 0, 90, 180,
// 270 deg):
//   gimbal axis   g_i      = [sin b cos phi_i, sin b sin phi_i, cos b]
//   spin at 0     s0_i     = [-sin phi_i, cos phi_i, 0]
//   spin axis     s_i(d)   = cos d s0_i + sin d (g_i x s0_i)
//   momentum      h_i      = h_f s_i                      (P1 eq. 30)
//   Jacobian col  A_i      = dh_i/dd = h_f (g_i x s_i)     (P1 eq. 75, times h_f)
// Roof arrays and configured axes (any g_i, s0_i) use the same formulas. The torque
// direction g x s is P1's transverse axis g_t (eq. 14); P2's a_t = a_s x a_g is its
// negative (P2 eq. 34-35, docs/design.md#erratum-p2-geometry).
// No I/O, no DDS; only loadClusterParams() and loadInitialActuators() touch the
// configuration reader.
#pragma once

#include "hil/config/params.hpp"
#include "hil/core/attitude.hpp"

#include <Eigen/Core>

#include <vector>

namespace hil::core {

/// Which actuator the cluster is (yaml cluster.type).
enum class ClusterType {
  kGcmg,   ///< gcmg: SGCMGs + cluster stepper about body z, constant wheel speed (P1 section 2.2)
  kVscmg,  ///< vscmg: variable-speed wheels, no stepper (P1 section 2.1)
  kSgcmg,  ///< sgcmg: plain SGCMG cluster, constant wheel speed, no stepper
};
inline constexpr config::Named<ClusterType> kClusterTypeTable[] = {
    {ClusterType::kGcmg, "gcmg"}, {ClusterType::kVscmg, "vscmg"}, {ClusterType::kSgcmg, "sgcmg"}};
/// YAML names of cluster.type.
inline constexpr config::Names<ClusterType> kClusterTypes{kClusterTypeTable};

/// How the axes are given (yaml cluster.geometry).
enum class Geometry {
  kPyramid,  ///< pyramid of skew angle beta, phi_i = 360 i / N (P1 eq. 30)
  kRoof,     ///< roof: CMG i on face i mod 2, faces tilted +-beta from z in the x-z plane
  kCustom,   ///< gimbal_axes_C / spin_axes0_C given column by column (cluster.gimbals)
};
inline constexpr config::Named<Geometry> kGeometryTable[] = {
    {Geometry::kPyramid, "pyramid"}, {Geometry::kRoof, "roof"}, {Geometry::kCustom, "custom"}};
/// YAML names of cluster.geometry.
inline constexpr config::Names<Geometry> kGeometries{kGeometryTable};

/// Cluster datasheet. Defaults are P1 Table 1 (with the J_s erratum, docs/design.md#erratum-js).
struct ClusterParams {
  ClusterType type = ClusterType::kGcmg;  ///< actuator kind (P1: gcmg)
  int count = 4;                          ///< number of CMGs N, 3..16, - (P1: 4)
  Geometry geometry = Geometry::kPyramid; ///< axes generated (pyramid, roof) or given (custom)
  double skew_angle = 54.73 * att::kDeg;  ///< pyramid skew / roof face angle beta, rad (P1 Table 1: 54.73 deg)
  Eigen::Matrix3Xd gimbal_axes_C;         ///< custom: unit gimbal axes g_i, cluster frame (3 x N)
  Eigen::Matrix3Xd spin_axes0_C;          ///< custom: unit spin axes at delta = 0, _|_ g_i (3 x N)
  double wheel_inertia = 9.5e-4;          ///< flywheel spin inertia J_s (P2 I_sw), kg m^2 (erratum: Table 1 prints 9.5e-5)
  double wheel_speed = 1047.2;            ///< nominal flywheel spin rate Omega (relative to its gimbal), rad/s (10000 rpm)
  double stepper_inertia = 38e-4;         ///< gcmg: cluster inertia about the stepper axis J_cmg_zz, kg m^2
  // Gimbal-frame inertias of one CMG (wheel + frame, about its own centre), used by the
  // full-order model (plant.fidelity: full_order; P1 eq. 8-15, P2 eq. 3, 16, 30-35).
  double frame_spin_inertia = 0.0;        ///< gimbal frame about the spin axis I_sg; I_s = J_s + I_sg, kg m^2
  double transverse_inertia = 0.0;        ///< total about the transverse axis I_t (P1 J_t), kg m^2
  double gimbal_inertia = 0.0;            ///< total about the gimbal axis I_g (P1 J_g), kg m^2

  /// Flywheel momentum h_f = J_s Omega, N m s (P1 eq. 31).
  double wheel_momentum() const { return wheel_inertia * wheel_speed; }
  /// Total spin-axis inertia I_s = J_s + I_sg, kg m^2 (P2 eq. 3).
  double spin_inertia() const { return wheel_inertia + frame_spin_inertia; }
  /// True for the GCMG: the cluster rotates about body z on the stepper.
  bool has_stepper() const { return type == ClusterType::kGcmg; }
};

/// "gcmg" | "vscmg" | "sgcmg".
inline const char* to_string(ClusterType t) { return kClusterTypes.name(t); }

/// The `cluster` keys, declared once (key, range, unit, meaning; the README's table).
void visit(config::Visitor& v, ClusterParams& p);
/// Every problem of `p`: the declared ranges (count in [kMinCmgs, kMaxCmgs], ...) and,
/// for custom axes, N of each, unit (1e-9) and orthogonal (1e-9). Keys are the YAML
/// keys (cluster.count, cluster.gimbals[1].gimbal_axis).
std::vector<config::Issue> check(const ClusterParams& p);

/// Reads section `cluster` of a scenario (geometry custom when `gimbals` is given;
/// axes typed to 6 digits are accepted within 1e-6 and made exactly unit and
/// orthogonal). Problems are recorded on the document with the key and the numbers
/// (Document::finish() throws them).
ClusterParams loadClusterParams(const hil::config::Node& root);

/// The actuators at t = 0 (section `initial`), read by the plant and the gateway from
/// this one declaration.
struct InitialActuators {
  Eigen::VectorXd gimbal_angle =  ///< rad, gimbal angles delta at t = 0; N, required in a file
      (Eigen::VectorXd(4) << -70.0, 0.0, 75.0, 0.0).finished() * att::kDeg;  // P1 Table 1
  Eigen::VectorXd gimbal_rate;   ///< rad/s at t = 0 (P2 Table 2); empty = at rest
  double stepper_angle = 0.0;    ///< rad, stepper angle theta_z at t = 0 (gcmg only)
};
/// Declares section `initial` for a cluster of `n` CMGs.
void visit_initial(config::Visitor& v, InitialActuators& a, std::size_t n);
/// Reads section `initial` for `n` CMGs; problems are recorded on the document.
InitialActuators loadInitialActuators(const hil::config::Node& root, std::size_t n);

/// Rotation of the cluster frame into the body frame by theta_z about z (P1 eq. 32).
Eigen::Matrix3d Rz(double theta_z);
/// dRz/dtheta_z.
Eigen::Matrix3d dRz(double theta_z);
/// Manipulability sqrt(det(J J^T)) of a 3 x n Jacobian (P1 eq. 25); 0 if det <= 0.
double manipulability(const Eigen::MatrixXd& jac);

/// Geometry of one cluster; cheap to query, immutable after construction. The
/// constant-speed functions use h_f = J_s Omega_nominal; the VSCMG ones take the wheel
/// speeds Omega (size N).
class GcmgCluster {
 public:
  /// Throws config::ConfigError (an std::invalid_argument) with check()'s issues.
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

  // --- variable wheel speeds (VSCMG, P1 section 2.1); body frame, theta_z = 0 without stepper.
  /// Transverse axes g_i x s_i(delta) as columns, cluster frame (3 x N): P1's g_t.
  Eigen::Matrix3Xd torque_axes(const Eigen::VectorXd& delta) const;
  /// h = sum J_s Omega_i s_i, cluster frame, N m s (P1 eq. 30-31 with h_i = J_s Omega_i).
  Eigen::Vector3d momentum(const Eigen::VectorXd& delta, const Eigen::VectorXd& Omega) const;
  /// C0 = [J_s s_i], body frame (3 x N): dh/dOmega (P1 eq. 13).
  Eigen::Matrix3Xd C0(const Eigen::VectorXd& delta, double theta_z = 0.0) const;
  /// C1 = [g_t_i J_s (Omega_i + omega_s_i)], omega_s_i = s_i . omega_B, body frame (3 x N) (P1 eq. 14).
  Eigen::Matrix3Xd C1(const Eigen::VectorXd& delta, const Eigen::VectorXd& Omega,
                      const Eigen::Vector3d& omega_B, double theta_z = 0.0) const;
  /// C2 = [g_t_i J_t omega_s_i], body frame (3 x N) (P1 eq. 15; J_t = transverse_inertia).
  Eigen::Matrix3Xd C2(const Eigen::VectorXd& delta, const Eigen::Vector3d& omega_B,
                      double theta_z = 0.0) const;
  /// B = [g_i J_g], body frame (3 x N) (P1 eq. 12; J_g = gimbal_inertia).
  Eigen::Matrix3Xd B(double theta_z = 0.0) const;

 private:
  ClusterParams p_;
  double h_f_ = 0.0;
  Eigen::Matrix3Xd g_;   // gimbal axes
  Eigen::Matrix3Xd s0_;  // spin axes at delta = 0
  Eigen::Matrix3Xd t0_;  // g x s0
};

}  // namespace hil::core
