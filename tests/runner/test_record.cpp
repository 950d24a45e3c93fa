// summarize(), write_csv() and write_summary_json() on small synthetic records
// whose figures are known by construction.
#include "hil/core/attitude.hpp"
#include "hil/runner/record.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace {

using hil::runner::Record;
using hil::runner::Row;
using hil::runner::Summary;

constexpr double kRad2Deg = 180.0 / 3.14159265358979323846;
constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kDt = 0.1;

Eigen::Vector4d roll(double deg) { return hil::att::from_axis_angle(Eigen::Vector3d::UnitX(), deg * kDeg); }

/// Rows at t = k * 0.1 s rolling towards the -90 deg target, with known extremes.
Record synthetic() {
  const double roll_deg[] = {0.0, -30.0, -60.0, -89.5, -90.7, -90.2};
  const double manip_R[] = {0.9, 0.5, 0.3, 0.4, 0.6, 0.7};
  const double manip_A[] = {0.8, 0.2, 0.25, 0.5, 0.6, 0.65};
  Record r;
  for (int k = 0; k < 6; ++k) {
    Row row;
    row.state.step = static_cast<std::uint64_t>(k);
    row.state.t_s = kDt * k;
    row.state.q_BN = roll(roll_deg[k]);
    row.state.omega_B = Eigen::Vector3d(k == 2 ? -0.5 : -0.1 * k, k == 3 ? 0.02 : 0.0, k == 4 ? -0.03 : 0.01);
    row.state.gimbal_angle = Eigen::VectorXd::Constant(4, 0.1 * k);
    row.state.gimbal_rate = Eigen::VectorXd::Constant(4, -0.01 * k);
    row.state.stepper_angle = -0.3 * k;
    row.state.stepper_rate = -0.3;
    row.has_status = true;
    row.status.manipulability_R = manip_R[k];
    row.status.manipulability_A = manip_A[k];
    row.status.gimbal_rate_saturated = (k == 1 || k == 2);
    row.status.stepper_rate_saturated = (k == 3);
    r.rows.push_back(row);
  }
  return r;
}

TEST(runnerRecord, SummaryHasTheKnownFigures) {
  const Record r = synthetic();
  const Summary s = hil::runner::summarize(r, roll(-90.0), kDt);
  EXPECT_EQ(s.steps, 5);
  EXPECT_DOUBLE_EQ(s.duration_s, 0.5);
  // Extremes of roll; pitch and yaw stay zero for a pure roll.
  EXPECT_NEAR(s.min_euler_deg[0], -90.7, 1e-9);
  EXPECT_NEAR(s.max_euler_deg[0], 0.0, 1e-9);
  for (int i = 1; i < 3; ++i) {
    EXPECT_NEAR(s.min_euler_deg[i], 0.0, 1e-9);
    EXPECT_NEAR(s.max_euler_deg[i], 0.0, 1e-9);
  }
  // |omega| maxima per axis, sign ignored.
  EXPECT_NEAR(s.max_abs_omega_deg_s[0], 0.5 * kRad2Deg, 1e-12);
  EXPECT_NEAR(s.max_abs_omega_deg_s[1], 0.02 * kRad2Deg, 1e-12);
  EXPECT_NEAR(s.max_abs_omega_deg_s[2], 0.03 * kRad2Deg, 1e-12);
  // Minimum manipulability and when it happened.
  EXPECT_EQ(s.min_manipulability_R, 0.3);
  EXPECT_DOUBLE_EQ(s.min_manipulability_R_t_s, 0.2);
  EXPECT_EQ(s.min_manipulability_A, 0.2);
  EXPECT_DOUBLE_EQ(s.min_manipulability_A_t_s, 0.1);
  EXPECT_EQ(s.final_manipulability_R, 0.7);
  EXPECT_EQ(s.final_manipulability_A, 0.65);
  // Errors 90, 60, 30, 0.5, 0.7, 0.2 deg: last outside 1 deg at 0.2 s, inside from 0.3 s.
  EXPECT_NEAR(s.settle_1deg_s, 0.3, 1e-12);
  // Final errors against the target.
  EXPECT_NEAR(s.final_attitude_error_deg, 0.2, 1e-9);
  EXPECT_NEAR(s.final_euler_error_deg[0], -0.2, 1e-9);
  EXPECT_NEAR(s.final_euler_error_deg[1], 0.0, 1e-9);
  EXPECT_NEAR(s.final_euler_error_deg[2], 0.0, 1e-9);
  ASSERT_EQ(s.final_gimbal_deg.size(), 4);
  EXPECT_NEAR(s.final_gimbal_deg[3], 0.5 * kRad2Deg, 1e-12);
  EXPECT_NEAR(s.final_theta_z_deg, -1.5 * kRad2Deg, 1e-12);
  // Saturation time: 2 and 1 steps of dt.
  EXPECT_NEAR(s.gimbal_saturated_s, 0.2, 1e-12);
  EXPECT_NEAR(s.stepper_saturated_s, 0.1, 1e-12);
}

TEST(runnerRecord, SummaryIgnoresRowsWithoutStatus) {
  // Realtime: rows the controller never answered carry no status; their (zero)
  // diagnostics must not count, and the final figures come from the last status.
  Record r = synthetic();
  r.rows[1].has_status = false;
  r.rows[1].status.manipulability_R = 0.0;
  r.rows[1].status.manipulability_A = 0.0;
  r.rows[1].status.gimbal_rate_saturated = true;
  r.rows.back().has_status = false;
  r.rows.back().status.manipulability_R = 0.0;
  const Summary s = hil::runner::summarize(r, roll(-90.0), kDt);
  EXPECT_EQ(s.min_manipulability_R, 0.3);
  EXPECT_EQ(s.min_manipulability_A, 0.25);
  EXPECT_DOUBLE_EQ(s.min_manipulability_A_t_s, 0.2);
  EXPECT_EQ(s.final_manipulability_R, 0.6);  // row 4, the last with a status
  EXPECT_NEAR(s.gimbal_saturated_s, 0.1, 1e-12);
}

TEST(runnerRecord, SettleIsNeverWhenTheLastStateIsOutside) {
  Record r = synthetic();
  r.rows.back().state.q_BN = roll(-88.0);
  const Summary s = hil::runner::summarize(r, roll(-90.0), kDt);
  EXPECT_EQ(s.settle_1deg_s, -1.0);
  EXPECT_NEAR(s.final_attitude_error_deg, 2.0, 1e-9);
}

TEST(runnerRecord, SettleIsTheStartWhenAlwaysInside) {
  // Every state within 1 deg of the target from the first row on: "from then on"
  // holds from the first row's time (0 s), not "never" and not a negative time.
  Record r = synthetic();
  for (auto& row : r.rows) row.state.q_BN = roll(-90.3);
  const Summary s = hil::runner::summarize(r, roll(-90.0), kDt);
  EXPECT_EQ(s.settle_1deg_s, 0.0) << "settle_1deg_s = " << s.settle_1deg_s;
}

TEST(runnerRecord, EulerErrorsWrapAcross180Degrees) {
  // Roll 179.5 deg against a target of -179.5 deg is 1 deg off, not 359 (P2 example 2's
  // yaw crosses +-180 deg on its way to q_f).
  Record r = synthetic();
  for (auto& row : r.rows) row.state.q_BN = roll(179.5);
  const Summary s = hil::runner::summarize(r, roll(-179.5), kDt);
  EXPECT_NEAR(s.final_euler_error_deg[0], -1.0, 1e-9);
  EXPECT_NEAR(s.final_attitude_error_deg, 1.0, 1e-9);
  EXPECT_EQ(s.settle_1deg_s, -1.0);  // 1 deg is not inside "< 1 deg"
  for (auto& row : r.rows) row.state.q_BN = roll(179.8);
  EXPECT_EQ(hil::runner::summarize(r, roll(-179.8), kDt).settle_1deg_s, 0.0);
}

TEST(runnerRecord, EmptyRecordGivesAnEmptySummary) {
  const Summary s = hil::runner::summarize(Record{}, roll(-90.0), kDt);
  EXPECT_EQ(s.steps, 0);
  EXPECT_EQ(s.duration_s, 0.0);
  EXPECT_EQ(s.final_gimbal_deg.size(), 0);
}

/// Fields of a CSV line, empty ones included (also a trailing one, which getline drops).
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t from = 0;
  for (;;) {
    const std::size_t comma = line.find(',', from);
    out.push_back(line.substr(from, comma == std::string::npos ? std::string::npos : comma - from));
    if (comma == std::string::npos) return out;
    from = comma + 1;
  }
}

TEST(runnerRecord, CsvHeaderColumns) {
  std::ostringstream os;
  hil::runner::write_csv(os, synthetic());
  std::istringstream in(os.str());
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header,
            "step,t_s,q0,q1,q2,q3,roll_deg,pitch_deg,yaw_deg,omega_x_deg_s,omega_y_deg_s,omega_z_deg_s,"
            "gimbal_1_deg,gimbal_2_deg,gimbal_3_deg,gimbal_4_deg,"
            "gimbal_rate_1_deg_s,gimbal_rate_2_deg_s,gimbal_rate_3_deg_s,gimbal_rate_4_deg_s,"
            "theta_z_deg,theta_z_rate_deg_s,h_x_Nms,h_y_Nms,h_z_Nms,"
            "torque_cmd_x_Nm,torque_cmd_y_Nm,torque_cmd_z_Nm,manipulability,manipulability_A,sigma_min,"
            "gimbal_rate_saturated,stepper_rate_saturated,"
            "torque_request_x_Nm,torque_request_y_Nm,torque_request_z_Nm,"
            "torque_produced_x_Nm,torque_produced_y_Nm,torque_produced_z_Nm,"
            "singular_direction_x,singular_direction_y,singular_direction_z,"
            "damping,command_error_Nm,has_reference,reference_error_Nm,"
            "gimbal_accel_cmd_1_deg_s2,gimbal_accel_cmd_2_deg_s2,gimbal_accel_cmd_3_deg_s2,gimbal_accel_cmd_4_deg_s2,"
            "gimbal_torque_cmd_1_Nm,gimbal_torque_cmd_2_Nm,gimbal_torque_cmd_3_Nm,gimbal_torque_cmd_4_Nm,"
            "safe,fault_bits,commands_accepted,rejected_not_finite,rejected_wrong_size,rejected_over_limit,"
            "rejected_stale,rejected_unexpected_source,rejected_out_of_sequence,"
            "gimbal_torque_applied_1_Nm,gimbal_torque_applied_2_Nm,gimbal_torque_applied_3_Nm,gimbal_torque_applied_4_Nm");
  // One line per row, each with as many fields as the header.
  const std::size_t cols = split(header).size();
  std::string line;
  int rows = 0;
  while (std::getline(in, line)) {
    EXPECT_EQ(split(line).size(), cols) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 6);
}

TEST(runnerRecord, CsvRowRoundTripsEveryDoubleExactly) {
  Row row;
  row.state.step = 123;
  row.state.t_s = 1.23;
  row.state.q_BN = Eigen::Vector4d(0.3, -0.4, 0.5, 0.6).normalized();
  row.state.omega_B = Eigen::Vector3d(1.0 / 3.0, -2.0 / 7.0, 1e-17);
  row.state.gimbal_angle = Eigen::Vector3d(0.1, -1.0 / 3.0, 2.0 / 3.0);
  row.state.gimbal_rate = Eigen::Vector3d(-0.7, 1e-300, 0.123456789012345678);
  row.state.stepper_angle = -1.5707963267948966;
  row.state.stepper_rate = 0.87266462599716477;
  row.state.h_cluster_B = Eigen::Vector3d(0.99482, -1.0 / 9.0, 6.02214076e23);
  row.has_status = true;
  row.status.torque_cmd_B = Eigen::Vector3d(-0.1, 0.2, -1.0 / 3.0);
  row.status.manipulability_R = 0.44597865384321298;
  row.status.manipulability_A = 1.0 / 7.0;
  row.status.sigma_min = 3.0e-17;
  row.status.gimbal_rate_saturated = true;
  row.status.stepper_rate_saturated = false;
  row.status.torque_request_B = Eigen::Vector3d(0.1, -1.0 / 3.0, 2e-17);
  row.status.torque_produced_B = Eigen::Vector3d(0.099999999999999992, -0.33, -0.0);
  row.status.singular_direction_B = Eigen::Vector3d(0.48, -0.6, 0.64);
  row.status.damping = 1.0e-3 / 3.0;
  row.status.command_error_Nm = 2.0000000000000004e-4;
  row.status.has_reference = true;
  row.status.reference_error_Nm = 0.1 / 7.0;
  row.status.gimbal_accel_cmd = Eigen::Vector3d(0.5, -1.0 / 3.0, 1e-300);
  row.status.gimbal_torque_cmd = Eigen::Vector3d(-0.002, 1.0 / 9.0, 0.0);
  row.has_act = true;
  row.act.gimbal_torque = Eigen::Vector3d(1.0 / 3.0, -0.0, 1e-300);
  Record r;
  r.rows.push_back(row);
  std::ostringstream os;
  hil::runner::write_csv(os, r);
  std::istringstream in(os.str());
  std::string header, line;
  std::getline(in, header);
  std::getline(in, line);
  const auto f = split(line);
  const auto st = row.state;
  const Eigen::Vector3d e = hil::att::euler321(st.q_BN) * kRad2Deg;
  std::vector<double> want = {st.t_s, st.q_BN[0], st.q_BN[1], st.q_BN[2], st.q_BN[3], e[0], e[1], e[2]};
  for (int i = 0; i < 3; ++i) want.push_back(st.omega_B[i] * kRad2Deg);
  for (int i = 0; i < 3; ++i) want.push_back(st.gimbal_angle[i] * kRad2Deg);
  for (int i = 0; i < 3; ++i) want.push_back(st.gimbal_rate[i] * kRad2Deg);
  want.push_back(st.stepper_angle * kRad2Deg);
  want.push_back(st.stepper_rate * kRad2Deg);
  for (int i = 0; i < 3; ++i) want.push_back(st.h_cluster_B[i]);
  for (int i = 0; i < 3; ++i) want.push_back(row.status.torque_cmd_B[i]);
  want.push_back(row.status.manipulability_R);
  want.push_back(row.status.manipulability_A);
  want.push_back(row.status.sigma_min);
  std::vector<double> want_new;  // after the two saturation flags
  const auto& c = row.status;
  for (int i = 0; i < 3; ++i) want_new.push_back(c.torque_request_B[i]);
  for (int i = 0; i < 3; ++i) want_new.push_back(c.torque_produced_B[i]);
  for (int i = 0; i < 3; ++i) want_new.push_back(c.singular_direction_B[i]);
  want_new.push_back(c.damping);
  want_new.push_back(c.command_error_Nm);
  want_new.push_back(1.0);  // has_reference
  want_new.push_back(c.reference_error_Nm);
  for (int i = 0; i < 3; ++i) want_new.push_back(c.gimbal_accel_cmd[i] * kRad2Deg);
  for (int i = 0; i < 3; ++i) want_new.push_back(c.gimbal_torque_cmd[i]);
  ASSERT_EQ(f.size(), 1 + want.size() + 2 + want_new.size() + 9 + 3) << line;  // + the 9 health cells, 3 applied torques
  ASSERT_EQ(split(header).size(), f.size()) << header;
  EXPECT_EQ(f[0], "123");
  for (std::size_t i = 0; i < want.size(); ++i) {
    const double got = std::strtod(f[i + 1].c_str(), nullptr);
    EXPECT_EQ(got, want[i]) << "column " << i + 1 << " '" << f[i + 1] << "' does not round-trip";
  }
  EXPECT_EQ(f[1 + want.size()], "1");
  EXPECT_EQ(f[2 + want.size()], "0");
  EXPECT_EQ(f[3 + want.size() + 11], "1") << "has_reference";
  for (std::size_t i = 0; i < want_new.size(); ++i) {
    const std::size_t col = 3 + want.size() + i;
    const double got = std::strtod(f[col].c_str(), nullptr);
    EXPECT_TRUE(std::memcmp(&got, &want_new[i], sizeof got) == 0)  // -0.0 stays -0.0
        << "column " << col << " (" << split(header)[col] << ") '" << f[col] << "' does not round-trip";
  }
  for (int i = 0; i < 3; ++i) {
    const std::size_t col = f.size() - 3 + i;
    const double got = std::strtod(f[col].c_str(), nullptr);
    EXPECT_TRUE(std::memcmp(&got, &row.act.gimbal_torque[i], sizeof got) == 0)
        << "column " << col << " (" << split(header)[col] << ") '" << f[col] << "' does not round-trip";
  }
}

TEST(runnerRecord, CsvHealthCellsCarryTheGatewaysAnswerAndAreEmptyWithoutOne) {
  Record r = synthetic();
  r.rows.resize(2);
  r.rows[0].has_act = true;
  r.rows[0].act.safe = true;
  r.rows[0].act.fault_bits = hil::kFaultBackend | hil::kFaultDriveError;
  r.rows[0].act.commands_accepted = 41;
  for (int i = 0; i < static_cast<int>(hil::RejectReason::kCount); ++i) r.rows[0].act.rejected[i] = 10 + i;
  r.rows[0].act.gimbal_torque = Eigen::Vector4d(0.25, -1.0 / 3.0, 0.0, 1e-3);  // torque drives
  r.rows[1].has_act = false;  // the final step: published, not answered
  std::ostringstream os;
  hil::runner::write_csv(os, r);
  std::istringstream in(os.str());
  std::string header, a, b;
  std::getline(in, header);
  std::getline(in, a);
  std::getline(in, b);
  const auto names = split(header);
  const auto fa = split(a), fb = split(b);
  const auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
  };
  EXPECT_EQ(fa[col("safe")], "1");
  EXPECT_EQ(fa[col("fault_bits")], std::to_string(hil::kFaultBackend | hil::kFaultDriveError));
  EXPECT_EQ(fa[col("commands_accepted")], "41");
  EXPECT_EQ(fa[col("rejected_not_finite")], "10");
  EXPECT_EQ(fa[col("rejected_out_of_sequence")], "15");
  EXPECT_EQ(col("rejected_out_of_sequence") + 1, col("gimbal_torque_applied_1_Nm"));
  EXPECT_EQ(col("gimbal_torque_applied_4_Nm"), names.size() - 1);
  for (int i = 1; i <= 4; ++i) {
    const std::string g = "gimbal_torque_applied_" + std::to_string(i) + "_Nm";
    EXPECT_EQ(std::strtod(fa[col(g)].c_str(), nullptr), r.rows[0].act.gimbal_torque[i - 1]) << g;
    EXPECT_EQ(fb[col(g)], "") << g;
  }
  EXPECT_EQ(fa[col("gimbal_torque_applied_3_Nm")], "0");  // a zero torque is a value, not empty
  for (const char* c : {"safe", "fault_bits", "commands_accepted", "rejected_stale"}) EXPECT_EQ(fb[col(c)], "") << c;
  EXPECT_EQ(fb.size(), names.size());
  // Rate drives answer without torques: the cells are empty, the row as wide as the header.
  r.rows[0].act.gimbal_torque.resize(0);
  std::ostringstream rate;
  hil::runner::write_csv(rate, r);
  std::istringstream rin(rate.str());
  std::getline(rin, header);
  std::getline(rin, a);
  const auto fr = split(a);
  ASSERT_EQ(fr.size(), names.size());
  EXPECT_EQ(fr[col("gimbal_torque_applied_1_Nm")], "");
  EXPECT_EQ(fr[col("commands_accepted")], "41");
}

TEST(runnerRecord, CsvGimbalLoopCellsAreEmptyWithoutGimbalLoopOutputs) {
  // Row 0 rate steering (no gimbal-loop outputs), row 1 gimbal loop on, row 2 no status:
  // every row keeps the header's column count, the missing outputs are empty cells.
  Record r = synthetic();
  r.rows.resize(3);
  r.rows[1].status.gimbal_accel_cmd = Eigen::Vector4d(1.0, -2.0, 0.0, 0.5);
  r.rows[1].status.gimbal_torque_cmd = Eigen::Vector4d(0.01, -0.02, 0.0, 0.005);
  r.rows[2].has_status = false;
  std::ostringstream os;
  hil::runner::write_csv(os, r);
  std::istringstream in(os.str());
  std::string header, line;
  std::getline(in, header);
  const auto names = split(header);
  const auto col = [&](const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    return static_cast<std::size_t>(it - names.begin());
  };
  ASSERT_LT(col("gimbal_accel_cmd_1_deg_s2"), names.size()) << header;
  ASSERT_EQ(col("gimbal_torque_cmd_4_Nm"), col("safe") - 1) << header;
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) rows.push_back(split(line));
  ASSERT_EQ(rows.size(), 3u);
  for (const auto& f : rows) ASSERT_EQ(f.size(), names.size());
  for (int i = 1; i <= 4; ++i) {
    const std::string a = "gimbal_accel_cmd_" + std::to_string(i) + "_deg_s2";
    const std::string g = "gimbal_torque_cmd_" + std::to_string(i) + "_Nm";
    EXPECT_EQ(rows[0][col(a)], "") << a;
    EXPECT_EQ(rows[0][col(g)], "") << g;
    EXPECT_EQ(rows[2][col(a)], "") << a;
    EXPECT_EQ(std::strtod(rows[1][col(a)].c_str(), nullptr), r.rows[1].status.gimbal_accel_cmd[i - 1] * kRad2Deg);
    EXPECT_EQ(std::strtod(rows[1][col(g)].c_str(), nullptr), r.rows[1].status.gimbal_torque_cmd[i - 1]);
  }
  EXPECT_EQ(rows[1][col("gimbal_accel_cmd_3_deg_s2")], "0");  // a zero command is a value, not empty
  EXPECT_EQ(rows[0][col("has_reference")], "0");
}

const char* const kSummaryKeys[] = {
    "scenario", "mode", "duration_s", "steps", "final_attitude_error_deg", "final_euler_error_deg",
    "min_euler_deg", "max_euler_deg", "settle_1deg_s", "max_abs_omega_deg_s", "final_gimbal_deg",
    "final_theta_z_deg", "min_manipulability_R", "min_manipulability_R_t_s", "min_manipulability_A",
    "min_manipulability_A_t_s", "final_manipulability_R", "final_manipulability_A", "gimbal_saturated_s",
    "stepper_saturated_s"};

TEST(runnerRecord, SummaryJsonParsesAndHasTheKeys) {
  const Summary s = hil::runner::summarize(synthetic(), roll(-90.0), kDt);
  std::ostringstream os;
  hil::runner::write_summary_json(os, s, "gcmg_roll90", "in-process");
  YAML::Node j;
  ASSERT_NO_THROW(j = YAML::Load(os.str())) << os.str();
  ASSERT_TRUE(j.IsMap()) << os.str();
  for (const char* k : kSummaryKeys) EXPECT_TRUE(j[k].IsDefined()) << "missing key " << k;
  EXPECT_EQ(j.size(), std::size(kSummaryKeys)) << os.str();
  EXPECT_EQ(j["scenario"].as<std::string>(), "gcmg_roll90");
  EXPECT_EQ(j["mode"].as<std::string>(), "in-process");
  EXPECT_EQ(j["steps"].as<long>(), 5);
  // Full precision: the numbers come back exactly.
  EXPECT_EQ(j["duration_s"].as<double>(), s.duration_s);
  EXPECT_EQ(j["settle_1deg_s"].as<double>(), s.settle_1deg_s);
  EXPECT_EQ(j["final_attitude_error_deg"].as<double>(), s.final_attitude_error_deg);
  EXPECT_EQ(j["min_manipulability_R_t_s"].as<double>(), s.min_manipulability_R_t_s);
  EXPECT_EQ(j["final_theta_z_deg"].as<double>(), s.final_theta_z_deg);
  ASSERT_TRUE(j["final_euler_error_deg"].IsSequence());
  ASSERT_EQ(j["final_euler_error_deg"].size(), 3u);
  EXPECT_EQ(j["final_euler_error_deg"][0].as<double>(), s.final_euler_error_deg[0]);
  ASSERT_EQ(j["final_gimbal_deg"].size(), 4u);
  EXPECT_EQ(j["final_gimbal_deg"][2].as<double>(), s.final_gimbal_deg[2]);
  EXPECT_EQ(j["min_euler_deg"][0].as<double>(), s.min_euler_deg[0]);
  EXPECT_EQ(j["max_abs_omega_deg_s"][0].as<double>(), s.max_abs_omega_deg_s[0]);
}

/// summary.json parses as strict JSON (no NaN or inf tokens: nlohmann_json's parser
/// refuses them) and every value of the flat object is a string, number, null or an
/// array of numbers or nulls.
void expect_strict_json_values(const std::string& text) {
  nlohmann::json j;
  ASSERT_NO_THROW(j = nlohmann::json::parse(text)) << text;
  ASSERT_TRUE(j.is_object()) << text;
  for (const auto& [key, v] : j.items()) {
    if (v.is_array()) {
      for (const auto& x : v) EXPECT_TRUE(x.is_number() || x.is_null()) << key << ": " << x.dump();
      continue;
    }
    EXPECT_TRUE(v.is_string() || v.is_number() || v.is_null()) << key << ": " << v.dump();
  }
}

TEST(runnerRecord, SummaryJsonIsStrictJson) {
  const Summary s = hil::runner::summarize(synthetic(), roll(-90.0), kDt);
  std::ostringstream os;
  hil::runner::write_summary_json(os, s, "gcmg_roll90", "lockstep");
  expect_strict_json_values(os.str());
}

TEST(runnerRecord, SummaryJsonStaysStrictJsonWithoutAnyControllerStatus) {
  // A realtime run whose controller never answered: no row has a status, so the
  // minimum manipulability has no value. summary.json must still be valid JSON
  // (JSON has no inf/nan tokens).
  Record r = synthetic();
  for (auto& row : r.rows) row.has_status = false;
  const Summary s = hil::runner::summarize(r, roll(-90.0), kDt);
  std::ostringstream os;
  hil::runner::write_summary_json(os, s, "gcmg_roll90", "realtime");
  expect_strict_json_values(os.str());
  // A figure that does not exist is null, not a made-up number.
  EXPECT_NE(os.str().find("\"min_manipulability_R\": null"), std::string::npos) << os.str();
  EXPECT_NE(os.str().find("\"min_manipulability_A\": null"), std::string::npos);
}

TEST(runnerRecord, SummaryJsonEscapesTheRunName) {
  // A run name is the user's text: quotes, backslashes, control characters and
  // non-ASCII must come back as they were, in valid JSON.
  const Summary s = hil::runner::summarize(synthetic(), roll(-90.0), kDt);
  for (const std::string& name : {std::string("roll \"90\" deg"), std::string("C:\\runs\\p1"),
                                 std::string("tab\there\nnewline"), std::string("\xce\xb8_z sweep"),
                                 std::string("\"\\\"")}) {
    std::ostringstream os;
    hil::runner::write_summary_json(os, s, name, "in-process");
    expect_strict_json_values(os.str());
    nlohmann::json j;
    ASSERT_NO_THROW(j = nlohmann::json::parse(os.str())) << os.str();
    EXPECT_EQ(j["scenario"].get<std::string>(), name) << os.str();
    EXPECT_EQ(j["mode"].get<std::string>(), "in-process");
    EXPECT_EQ(j.size(), std::size(kSummaryKeys));
  }
}

}  // namespace
