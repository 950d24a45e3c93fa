// Singularity analysis of a CMG cluster at one gimbal configuration (P1 section 3):
// Jacobian, SVD, manipulability (P1 eq. 25), singularity type by P1 eq. 64-81 and
// controllability rank of the linearised attitude dynamics by P1 eq. 82-85. No I/O.
//
//   A (unit)  = dh/ddelta / h_f, body frame (P1 eq. 75 rotated by Rz(theta_z))
//   u         = null(A^T): left singular vector of the smallest singular value  (P1 eq. 79)
//   Z         = null(A): right singular vectors of the zero singular values     (P1 eq. 74, 78)
//   E         = diag(u^T h_i), h_i unit spin axes                                (P1 eq. 73, 80)
//   V         = Z^T E Z; sign-definite: elliptic (no null motion), else hyperbolic (P1 eq. 76, 81)
//   x = [omega; q_v], x_dot = A_l x + B_l u_s at omega = 0, q_v = 0 (J as given):
//     A_l = [J^-1 [h x], 0; I/2, 0], B_l = [-J^-1 Jac; 0]                        (P1 eq. 82-84)
//     C_l = [B_l, A_l B_l, ..., A_l^5 B_l], rank(C_l)                            (P1 eq. 85)
#pragma once

#include "hil/core/cluster.hpp"

#include <Eigen/Core>

namespace hil::controller {

/// Singularity type of P1 eq. 76.
enum class SingularityType {
  kNone,        ///< full rank: not singular
  kElliptic,    ///< V sign-definite: no null motion escapes it
  kHyperbolic,  ///< V indefinite or semi-definite: null motion exists (degenerate if V has a zero eigenvalue)
};
const char* singularity_type_name(SingularityType t);

/// Result of analyze_configuration().
struct ConfigurationAnalysis {
  Eigen::VectorXd delta;            ///< gimbal angles, rad
  double theta_z = 0.0;             ///< cluster angle, rad
  double h_f = 0.0;                 ///< wheel momentum, N m s
  Eigen::MatrixXd jacobian;         ///< Rz A, body frame, N m s (3 x N; P1 eq. 36)
  Eigen::MatrixXd jacobian_unit;    ///< the same over h_f (P1 eq. 75 at theta_z = 0)
  Eigen::Vector3d h;                ///< cluster momentum Rz h, body frame, N m s (P1 eq. 30)
  Eigen::Vector3d singular_values = Eigen::Vector3d::Zero();  ///< of jacobian, N m s, descending
  Eigen::Matrix3d U = Eigen::Matrix3d::Identity();            ///< left singular vectors (columns)
  double manipulability = 0.0;      ///< sqrt(det(A A^T)) of jacobian (P1 eq. 25), (N m s)^3
  int rank = 0;                     ///< numerical rank of jacobian (S_i > tol S_11)
  Eigen::Vector3d stepper_column = Eigen::Vector3d::Zero();  ///< D = dRz/dtheta h, N m s (P1 eq. 37)
  double manipulability_R = 0.0;    ///< of [Rz A, D] at omega = 0 (P1 eq. 38)
  int rank_R = 0;                   ///< numerical rank of [Rz A, D]
  SingularityType type = SingularityType::kNone;
  bool degenerate = false;          ///< V has a (numerically) zero eigenvalue
  Eigen::Vector3d u = Eigen::Vector3d::Zero();  ///< singular direction, unit, largest component > 0
  Eigen::MatrixXd Z;                ///< null(A), orthonormal columns (N x (N - rank))
  Eigen::VectorXd e;                ///< u^T h_i (unit h_i): the diagonal of E
  Eigen::MatrixXd V;                ///< Z^T E Z
  Eigen::VectorXd V_eigenvalues;    ///< ascending
  int controllability_rank = 0;     ///< rank(C_l) with u_s = delta_dot (P1 eq. 85), of 6
  int controllability_rank_stepper = 0;  ///< the same with u_s = [delta_dot; theta_z_dot]
};

/// Analysis at (delta, theta_z); J = spacecraft inertia (P1 takes I; the rank does not depend
/// on it). tol: relative threshold for ranks and zero eigenvalues. Never throws: a delta of
/// the wrong size or not finite gives a default result with rank 0.
ConfigurationAnalysis analyze_configuration(const core::GcmgCluster& c, const Eigen::VectorXd& delta,
                                            double theta_z,
                                            const Eigen::Matrix3d& J = Eigen::Matrix3d::Identity(),
                                            double tol = 1e-9);

/// rank(C_l) of P1 eq. 85 for a Jacobian jac (3 x m), cluster momentum h and inertia J.
int controllability_rank(const Eigen::MatrixXd& jac, const Eigen::Vector3d& h, const Eigen::Matrix3d& J,
                         double tol = 1e-9);

}  // namespace hil::controller
