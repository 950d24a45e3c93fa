#include "hil/tools/analyze_command.hpp"

#include "hil/config/config.hpp"
#include "hil/controller/analysis.hpp"
#include "hil/runner/scenario.hpp"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hil::tools {

namespace {

using att::kDeg;

std::string g(double v, int prec = 6) {
  if (std::abs(v) < 1e-12) v = 0.0;  // print -0 and 1e-17 noise as 0
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", prec, v);
  return b;
}

std::string row(const Eigen::MatrixXd& m, Eigen::Index r, int prec, int width) {
  std::string s;
  for (Eigen::Index c = 0; c < m.cols(); ++c) {
    char b[64];
    std::snprintf(b, sizeof b, "%*s", width, g(m(r, c), prec).c_str());
    s += b;
  }
  return s;
}

void print_matrix(const char* name, const Eigen::MatrixXd& m) {
  std::printf("%s\n", name);
  for (Eigen::Index r = 0; r < m.rows(); ++r) std::printf("  %s\n", row(m, r, 4, 10).c_str());
}

// A JSON figure is the text's figure at 12 significant digits (noise below 1e-12 as 0);
// JSON has no NaN or inf: a figure that has none is null (nlohmann_json writes null).
double figure(double v) { return std::strtod(g(v, 12).c_str(), nullptr); }

nlohmann::ordered_json json_vec(const Eigen::VectorXd& v) {
  auto a = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(figure(v[i]));
  return a;
}

nlohmann::ordered_json json_mat(const Eigen::MatrixXd& m) {
  auto a = nlohmann::ordered_json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) a.push_back(json_vec(m.row(r).transpose()));
  return a;
}

void print_json(const std::string& file, const controller::ConfigurationAnalysis& a, bool stepper) {
  nlohmann::ordered_json j;
  j["scenario"] = file;
  j["gimbal_deg"] = json_vec(a.delta / kDeg);
  j["theta_z_deg"] = figure(a.theta_z / kDeg);
  j["h_f_Nms"] = figure(a.h_f);
  j["has_stepper"] = stepper;
  j["jacobian_Nms"] = json_mat(a.jacobian);
  j["jacobian_unit"] = json_mat(a.jacobian_unit);
  j["momentum_Nms"] = json_vec(a.h);
  j["singular_values_Nms"] = json_vec(a.singular_values);
  j["left_singular_vectors"] = json_mat(a.U);
  j["manipulability"] = figure(a.manipulability);
  j["rank"] = a.rank;
  j["stepper_column_Nms"] = json_vec(a.stepper_column);
  j["manipulability_R"] = figure(a.manipulability_R);
  j["rank_R"] = a.rank_R;
  j["singularity_type"] = controller::singularity_type_name(a.type);
  j["degenerate"] = a.degenerate;
  j["singular_direction"] = json_vec(a.u);
  j["E_diagonal"] = json_vec(a.e);
  j["Z"] = json_mat(a.Z);
  j["V"] = json_mat(a.V);
  j["V_eigenvalues"] = json_vec(a.V_eigenvalues);
  j["controllability_rank"] = a.controllability_rank;
  j["controllability_rank_with_stepper"] = a.controllability_rank_stepper;
  // A file name that is not UTF-8 gets replacement characters, never an exception.
  std::printf("%s\n", j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace).c_str());
}

void print_text(const std::string& file, const controller::ConfigurationAnalysis& a, bool stepper) {
  std::printf("Singularity analysis: %s\n", file.c_str());
  std::printf("  gimbal angles  [%s] deg, theta_z %s deg, h_f %s N m s\n",
              row((a.delta / kDeg).transpose(), 0, 6, 8).c_str(), g(a.theta_z / kDeg).c_str(), g(a.h_f).c_str());
  std::printf("  cluster momentum h (body)     [%s] N m s\n", row(a.h.transpose(), 0, 5, 10).c_str());
  print_matrix("Jacobian Rz A / h_f (P1 eq. 36, 75):", a.jacobian_unit);
  std::printf("singular values of Rz A        [%s] N m s\n", row(a.singular_values.transpose(), 0, 5, 10).c_str());
  std::printf("manipulability sqrt(det(A A^T)) %s (P1 eq. 25), rank %d of 3\n", g(a.manipulability).c_str(), a.rank);
  if (stepper)
    std::printf("with the stepper column D = [%s] N m s: manipulability of R %s, rank %d\n",
                row(a.stepper_column.transpose(), 0, 4, 9).c_str(), g(a.manipulability_R).c_str(), a.rank_R);
  else
    std::printf("no stepper (cluster.type without one): R = A\n");
  std::printf("smallest singular direction u  [%s]\n", row(a.u.transpose(), 0, 4, 9).c_str());
  if (a.type == controller::SingularityType::kNone) {
    std::printf("singularity type               none (full rank)\n");
  } else {
    print_matrix("Z = null(A) (P1 eq. 78):", a.Z);
    std::printf("E = diag(u^T h_i)              [%s] (P1 eq. 80)\n", row(a.e.transpose(), 0, 4, 9).c_str());
    print_matrix("V = Z^T E Z (P1 eq. 81):", a.V);
    std::printf("eigenvalues of V               [%s]\n", row(a.V_eigenvalues.transpose(), 0, 4, 9).c_str());
    std::printf("singularity type               %s%s (P1 eq. 76: %s)\n", controller::singularity_type_name(a.type),
                a.degenerate ? ", degenerate" : "",
                a.type == controller::SingularityType::kElliptic ? "V sign-definite, no null motion escapes it"
                                                                  : "V not sign-definite, null motion exists");
  }
  if (stepper)
    std::printf("controllability rank (P1 eq. 85) %d of 6 with the gimbals, %d of 6 with gimbals + stepper\n",
                a.controllability_rank, a.controllability_rank_stepper);
  else
    std::printf("controllability rank (P1 eq. 85) %d of 6 with the gimbals\n", a.controllability_rank);
}

struct Options {
  std::string file;
  std::vector<double> gimbal_deg;  // empty: the scenario's initial angles
  std::optional<double> theta_deg;
  bool json = false;
};

int analyze(const Options& o);

}  // namespace

void add_analyze_command(cli::Program& hil) {
  auto o = std::make_shared<Options>();
  auto& cmd = hil.command("analyze",
                          "singularity analysis of a scenario's cluster at one configuration (P1 eq. 25, 73-85): "
                          "Jacobian, singular values, manipulability, singularity type, controllability",
                          [o] { return analyze(*o); });
  cmd.add_option("scenario", o->file, "the scenario file")->required()->type_name("SCENARIO.yaml");
  cmd.add_option("--gimbal-deg", o->gimbal_deg, "gimbal angles, one per CMG (default: the scenario's initial ones)")
      ->delimiter(',')
      ->check(cli::finite_number())
      ->type_name("d1,d2,...");
  cmd.add_option("--theta-z-deg", o->theta_deg, "cluster (stepper) angle (default: the scenario's initial one)")
      ->check(cli::finite_number())
      ->type_name("t");
  cmd.add_flag("--json", o->json, "print the analysis as JSON");
}

namespace {

int analyze(const Options& o) {
  const std::string& file = o.file;
  runner::Scenario s;
  try {
    s = runner::loadScenario(file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hil analyze: %s\n", e.what());
    return cli::kConfigRefused;
  }
  const int n = s.plant.cluster.count;
  Eigen::VectorXd delta = s.plant.initial.gimbal_angle;
  if (!o.gimbal_deg.empty()) {
    if (static_cast<int>(o.gimbal_deg.size()) != n) {
      std::fprintf(stderr, "hil analyze: --gimbal-deg needs %d angles (cluster.count), got %zu\n", n,
                   o.gimbal_deg.size());
      return cli::kUsage;
    }
    delta = Eigen::Map<const Eigen::VectorXd>(o.gimbal_deg.data(), n) * kDeg;
  }
  const double theta = o.theta_deg ? *o.theta_deg * kDeg : s.plant.initial.stepper_angle;
  try {
    const core::GcmgCluster cluster(s.plant.cluster);
    const auto a = controller::analyze_configuration(cluster, delta, theta, s.plant.inertia_B);
    const bool stepper = s.plant.cluster.has_stepper();
    if (o.json) print_json(file, a, stepper);
    else print_text(file, a, stepper);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hil analyze: %s\n", e.what());
    return cli::kConfigRefused;
  }
  return cli::kDone;
}

}  // namespace

}  // namespace hil::tools
