// What a run produced, step by step, and the figures drawn from it. The same code
// serves the in-process run and the recorder of a distributed run, so both give
// byte-identical files when the numbers are identical.
#pragma once

#include "hil/core/types.hpp"

#include <Eigen/Core>

#include <ostream>
#include <string>
#include <vector>

namespace hil::runner {

struct Row {
  PlantStateData state;
  ControllerStatusData status;
  bool has_status = false;
  /// What the drives did over step k (the gateway's answer to the command of step k);
  /// none for the final step, which is published and not answered.
  ActuatorStateData act;
  bool has_act = false;
};

struct Record {
  std::vector<Row> rows;  ///< one per plant step, in step order
};

/// Figures of a run against its final attitude target.
struct Summary {
  double duration_s = 0;
  long steps = 0;
  double final_attitude_error_deg = 0;   ///< principal angle of q_err at the end
  Eigen::Vector3d final_euler_error_deg = Eigen::Vector3d::Zero();  ///< 3-2-1 (roll, pitch, yaw) minus target
  Eigen::Vector3d min_euler_deg = Eigen::Vector3d::Zero();  ///< extremes of roll, pitch, yaw
  Eigen::Vector3d max_euler_deg = Eigen::Vector3d::Zero();
  double settle_1deg_s = -1;             ///< from then on every Euler error < 1 deg (-1: never)
  Eigen::Vector3d max_abs_omega_deg_s = Eigen::Vector3d::Zero();
  Eigen::VectorXd final_gimbal_deg;
  double final_theta_z_deg = 0;
  double min_manipulability_R = 0, min_manipulability_R_t_s = 0;
  double min_manipulability_A = 0, min_manipulability_A_t_s = 0;
  double final_manipulability_R = 0, final_manipulability_A = 0;
  double gimbal_saturated_s = 0;         ///< time with P1 eq. 87 scaling active
  double stepper_saturated_s = 0;        ///< time with the stepper rate clipped
};

/// `target_q` is the last scheduled attitude target (scalar-first).
Summary summarize(const Record& r, const Eigen::Vector4d& target_q, double dt_s);

/// timeseries.csv: one row per step, full double precision (%.17g). The header depends on
/// the number of CMGs N only; a row's cells that it lacks (no status, no actuator state)
/// are empty, not 0.
void write_csv(std::ostream& os, const Record& r);
void write_csv_header(std::ostream& os, long n_cmg);
void write_csv_row(std::ostream& os, const Row& row, long n_cmg);
void write_summary_json(std::ostream& os, const Summary& s, const std::string& scenario,
                        const std::string& mode);
/// The result table printed at the end of `hil run`.
std::string format_table(const Summary& s, const std::string& scenario, const std::string& mode);

}  // namespace hil::runner
