#include "hil/tools/analyze_command.hpp"

#include "hil/config/config.hpp"
#include "hil/controller/analysis.hpp"
#include "hil/runner/scenario.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstdio>
#include <exception>
#include <sstream>
#include <string>
#include <vector>

namespace hil::tools {

namespace {

using att::kDeg;

void usage(FILE* f) {
  std::fprintf(f,
               "usage: hil analyze SCENARIO.yaml [--gimbal-deg d1,d2,...] [--theta-z-deg t] [--json]\n"
               "  singularity analysis of the scenario's cluster (P1 eq. 25, 73-85) at the given\n"
               "  gimbal angles and cluster angle (default: the scenario's initial ones)\n");
}

bool parse_list(const std::string& s, std::vector<double>& out) {
  std::stringstream ss(s);
  std::string item;
  out.clear();
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      out.push_back(std::stod(item, &used));
      if (used != item.size() || !std::isfinite(out.back())) return false;
    } catch (const std::exception&) {
      return false;
    }
  }
  return !out.empty();
}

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

std::string json_vec(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + g(v[i], 12);
  return s + "]";
}

std::string json_mat(const Eigen::MatrixXd& m) {
  std::string s = "[";
  for (Eigen::Index r = 0; r < m.rows(); ++r) s += (r ? ", " : "") + json_vec(m.row(r).transpose());
  return s + "]";
}

void print_json(const std::string& file, const controller::ConfigurationAnalysis& a, bool stepper) {
  std::printf("{\n");
  std::printf("  \"scenario\": \"%s\",\n", file.c_str());
  std::printf("  \"gimbal_deg\": %s,\n", json_vec(a.delta / kDeg).c_str());
  std::printf("  \"theta_z_deg\": %s,\n", g(a.theta_z / kDeg, 12).c_str());
  std::printf("  \"h_f_Nms\": %s,\n", g(a.h_f, 12).c_str());
  std::printf("  \"has_stepper\": %s,\n", stepper ? "true" : "false");
  std::printf("  \"jacobian_Nms\": %s,\n", json_mat(a.jacobian).c_str());
  std::printf("  \"jacobian_unit\": %s,\n", json_mat(a.jacobian_unit).c_str());
  std::printf("  \"momentum_Nms\": %s,\n", json_vec(a.h).c_str());
  std::printf("  \"singular_values_Nms\": %s,\n", json_vec(a.singular_values).c_str());
  std::printf("  \"left_singular_vectors\": %s,\n", json_mat(a.U).c_str());
  std::printf("  \"manipulability\": %s,\n", g(a.manipulability, 12).c_str());
  std::printf("  \"rank\": %d,\n", a.rank);
  std::printf("  \"stepper_column_Nms\": %s,\n", json_vec(a.stepper_column).c_str());
  std::printf("  \"manipulability_R\": %s,\n", g(a.manipulability_R, 12).c_str());
  std::printf("  \"rank_R\": %d,\n", a.rank_R);
  std::printf("  \"singularity_type\": \"%s\",\n", controller::singularity_type_name(a.type));
  std::printf("  \"degenerate\": %s,\n", a.degenerate ? "true" : "false");
  std::printf("  \"singular_direction\": %s,\n", json_vec(a.u).c_str());
  std::printf("  \"E_diagonal\": %s,\n", json_vec(a.e).c_str());
  std::printf("  \"Z\": %s,\n", a.Z.size() ? json_mat(a.Z).c_str() : "[]");
  std::printf("  \"V\": %s,\n", a.V.size() ? json_mat(a.V).c_str() : "[]");
  std::printf("  \"V_eigenvalues\": %s,\n", json_vec(a.V_eigenvalues).c_str());
  std::printf("  \"controllability_rank\": %d,\n", a.controllability_rank);
  std::printf("  \"controllability_rank_with_stepper\": %d\n", a.controllability_rank_stepper);
  std::printf("}\n");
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

}  // namespace

int analyze_command(int argc, char** argv) {
  std::string file;
  std::vector<double> gimbal_deg;
  bool have_gimbals = false, have_theta = false, json = false;
  double theta_deg = 0.0;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&](const char* opt) -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "hil analyze: %s needs a value\n", opt);
        return nullptr;
      }
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      usage(stdout);
      return 0;
    } else if (a == "--json") {
      json = true;
    } else if (a == "--gimbal-deg") {
      const char* v = value("--gimbal-deg");
      if (!v) return 2;
      if (!parse_list(v, gimbal_deg)) {
        std::fprintf(stderr, "hil analyze: --gimbal-deg expects comma-separated numbers, got '%s'\n", v);
        return 2;
      }
      have_gimbals = true;
    } else if (a == "--theta-z-deg") {
      const char* v = value("--theta-z-deg");
      if (!v) return 2;
      std::vector<double> t;
      if (!parse_list(v, t) || t.size() != 1) {
        std::fprintf(stderr, "hil analyze: --theta-z-deg expects one number, got '%s'\n", v);
        return 2;
      }
      theta_deg = t[0];
      have_theta = true;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "hil analyze: unknown option '%s'\n", a.c_str());
      usage(stderr);
      return 2;
    } else if (file.empty()) {
      file = a;
    } else {
      std::fprintf(stderr, "hil analyze: one scenario file only, got '%s' and '%s'\n", file.c_str(), a.c_str());
      return 2;
    }
  }
  if (file.empty()) {
    usage(stderr);
    return 2;
  }
  runner::Scenario s;
  try {
    s = runner::loadScenario(file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hil analyze: %s\n", e.what());
    return 1;
  }
  const int n = s.plant.cluster.count;
  Eigen::VectorXd delta = s.plant.gimbal_angle0;
  if (have_gimbals) {
    if (static_cast<int>(gimbal_deg.size()) != n) {
      std::fprintf(stderr, "hil analyze: --gimbal-deg needs %d angles (cluster.count), got %zu\n", n,
                   gimbal_deg.size());
      return 2;
    }
    delta = Eigen::Map<const Eigen::VectorXd>(gimbal_deg.data(), n) * kDeg;
  }
  const double theta = have_theta ? theta_deg * kDeg : s.plant.stepper_angle0;
  try {
    const core::GcmgCluster cluster(s.plant.cluster);
    const auto a = controller::analyze_configuration(cluster, delta, theta, s.plant.inertia_B);
    const bool stepper = s.plant.cluster.has_stepper();
    if (json) print_json(file, a, stepper);
    else print_text(file, a, stepper);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hil analyze: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace hil::tools
