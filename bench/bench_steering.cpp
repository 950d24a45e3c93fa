// hil-bench: cost of one step of each steering law and of one plant step, and the time of
// the whole 20 s P1 scenario in process, next to a plain Eigen JacobiSVD of the same 3 x 5
// Jacobian measured in the same run; ratios are against that baseline.
// Usage: hil-bench [SCENARIO.yaml]   (default: scenarios/gcmg_roll90.yaml); hil-bench --help.
#include "hil/cli/program.hpp"
#include "hil/controller/acceleration.hpp"
#include "hil/controller/controller.hpp"
#include "hil/controller/gcmg_controller.hpp"
#include "hil/controller/steering.hpp"
#include "hil/plant/plant.hpp"
#ifdef HIL_BENCH_WITH_RUNNER
#include "hil/runner/in_process.hpp"
#include "hil/runner/scenario.hpp"
#endif

#include <Eigen/Dense>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;
using hil::att::kDeg;

volatile double g_sink = 0.0;  // keeps the optimiser from removing the measured work

// Median over `reps` batches of the time per call, ns.
double time_ns(const std::function<double()>& f, int calls, int reps = 7) {
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    double acc = 0.0;
    const auto t0 = Clock::now();
    for (int i = 0; i < calls; ++i) acc += f();
    const auto t1 = Clock::now();
    g_sink = g_sink + acc;
    t.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / calls);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// P1's scenario: the installed one beside an installed hil-bench, else the source tree's.
std::string default_scenario() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path installed = fs::read_symlink("/proc/self/exe", ec).parent_path() / "../share/hil/scenarios/gcmg_roll90.yaml";
  if (!ec && fs::exists(installed, ec)) return fs::weakly_canonical(installed, ec).string();
  return std::string(HIL_SCENARIO_DIR) + "/gcmg_roll90.yaml";
}

int run_benchmarks(const std::string& scenario) {
  using namespace hil::controller;
  const hil::core::GcmgCluster c{hil::core::ClusterParams{}};
  const Eigen::VectorXd d = (Eigen::VectorXd(4) << -70, 0, 75, 0).finished() * kDeg;  // P1 start
  const Eigen::Vector3d w(0.01, -0.02, 0.005), b(0.3, -0.1, 0.2);
  const Eigen::MatrixXd R = c.full_jacobian(d, 0.3, w);
  AvoidanceParams a61, a87;
  a61.h_ref = a87.h_ref = c.h_f();
  a87.rule = Avoidance::kSigma;
  const Eigen::VectorXd gamma = (Eigen::VectorXd(5) << 0, 0, 0, 0, 1).finished();
  const Eigen::VectorXd e = Eigen::VectorXd::LinSpaced(5, -1, 1);
  Eigen::MatrixXd Rv(3, 8);
  Rv << c.C0(d), c.C1(d, Eigen::VectorXd::Constant(4, 1047.2), w);
  const Eigen::VectorXd wv = (Eigen::VectorXd(8) << 6e5, 6e5, 6e5, 6e5, 10, 10, 10, 10).finished();
  const Eigen::VectorXd gv = (Eigen::VectorXd(8) << 1, 1, 1, 1, 0, 0, 0, 0).finished();
  const Eigen::VectorXd ev = Eigen::VectorXd::LinSpaced(8, -1, 1);

  const int calls = 20000;
  const double base = time_ns([&] { return Eigen::JacobiSVD<Eigen::MatrixXd>(R).singularValues()[2]; }, calls);
  struct Row {
    std::string name;
    double ns;
  };
  std::vector<Row> rows;
  rows.push_back({"Eigen JacobiSVD of R (3x5), values only [baseline]", base});
  rows.push_back({"moore_penrose (P1 eq. 43)", time_ns([&] { return moore_penrose(R, b)[0]; }, calls)});
  rows.push_back({"gcmg_null_motion (P1 eq. 53)",
                  time_ns([&] { return moore_penrose_null_motion(R, b, 1.0, gamma, e)[0]; }, calls)});
  rows.push_back({"singularity_robust, eq. 61 (P2 eq. 60)", time_ns([&] { return singularity_robust(R, b, a61)[0]; }, calls)});
  rows.push_back({"sda, eq. 87 (P2 eq. 71-72)",
                  time_ns([&] { return singular_direction_avoidance(R, b, a87)[0]; }, calls)});
  rows.push_back({"vscmg_weighted (P1 eq. 24-26, 3x8)", time_ns([&] {
                    const Eigen::MatrixXd P = weighted_inverse(Rv, wv);
                    return (P * b + null_motion(Rv, P, 1.0, gv, ev))[0];
                  }, calls)});

  // One whole controller step (attitude law + steering + limits) per law, P1 state.
  hil::PlantStateData s;
  s.gimbal_angle = d;
  s.stepper_angle = 0.3;
  s.omega_B = w;
  s.t_s = 3.0;
  s.wheel_speed = Eigen::VectorXd::Constant(4, 1047.2);
  for (Steering law : {Steering::kMoorePenrose, Steering::kGcmgNullMotion, Steering::kSingularityRobust,
                       Steering::kSda, Steering::kVscmgWeighted}) {
    ControllerParams p;
    p.steering = law;
    p.targets = {hil::AttitudeTargetData{0.0, {0.7071, -0.7071, 0, 0}}};
    auto ctrl = make_controller(p);
    std::uint64_t k = 0;
    rows.push_back({std::string("controller step, ") + steering_name(law), time_ns([&] {
                      s.step = ++k;
                      return ctrl->compute(s).gimbal_rate_cmd[0];
                    }, calls)});
  }

  // P2's acceleration loop (eq. 54-57: D, delta_ddot, omega_dot, gimbal torques) with SDA,
  // and the parts of it, on P2's cluster (full-order inertias).
  {
    ControllerParams p;
    p.cluster.type = hil::core::ClusterType::kSgcmg;
    p.cluster.skew_angle = 54.74 * kDeg;
    p.cluster.wheel_inertia = 0.05;
    p.cluster.wheel_speed = 36.0;
    p.cluster.transverse_inertia = 0.04;
    p.cluster.gimbal_inertia = 0.03;
    p.steering = Steering::kSda;
    p.gimbal_loop = GimbalLoop::kAcceleration;
    p.torque_law = TorqueLaw::kLyapunov;
    p.kp = p.kw = 1.0;
    p.spacecraft_inertia_B = Eigen::Vector3d(86.2, 85.1, 113.6).asDiagonal();
    p.avoidance.h_ref = 1.8;
    p.targets = {hil::AttitudeTargetData{0.0, {0, 0, 0, 1}}};
    auto ctrl = make_controller(p);
    hil::PlantStateData s2 = s;
    s2.stepper_angle = 0.0;
    s2.gimbal_rate = Eigen::VectorXd::Constant(4, 0.05);
    std::uint64_t k = 0;
    rows.push_back({"controller step, sda + acceleration loop (P2 eq. 47, 54-57)", time_ns([&] {
                      s2.step = ++k;
                      return ctrl->compute(s2).gimbal_rate_cmd[0];
                    }, calls)});
    const hil::core::GcmgCluster c2(p.cluster);
    const ActuatorMotion m{d, s2.gimbal_rate, Eigen::VectorXd::Constant(4, 0.01), 0.0, 0.0, 0.0};
    rows.push_back({"  of it: body_acceleration + gimbal_torque (P2 eq. 57)", time_ns([&] {
                      return gimbal_torque(c2, m, w, body_acceleration(c2, p.spacecraft_inertia_B, m, w))[0];
                    }, calls)});
  }

  // One plant step (RK4, P1 GCMG).
  hil::plant::PlantParams pp;
  auto plant = hil::plant::make_plant(pp);
  const Eigen::VectorXd rates = Eigen::VectorXd::Constant(4, 1e-3);
  rows.push_back({"plant step (P1 GCMG, RK4, dt 0.01 s)", time_ns([&] {
                    plant->advance(rates, 1e-3, 0.01);
                    return plant->state().omega_B[0];
                  }, calls)});

  std::printf("hil-bench: one call each, median of 7 batches of %d calls\n", calls);
  std::printf("  %-58s %12s %10s\n", "what", "ns/call", "x SVD");
  for (const auto& r : rows) std::printf("  %-58s %12.0f %10.2f\n", r.name.c_str(), r.ns, r.ns / base);

#ifdef HIL_BENCH_WITH_RUNNER
  try {
    const auto sc = hil::runner::loadScenario(scenario);
    const double run_ns = time_ns([&] { return hil::runner::run_in_process(sc).rows.back().state.omega_B[0]; }, 1, 5);
    const long steps = sc.run.steps();
    std::printf("  %-58s %12.3f ms %7.0f x SVD (%ld steps, %.0f ns/step = %.2f x SVD)\n",
                ("whole run in process: " + sc.run.name).c_str(), run_ns * 1e-6, run_ns / base, steps,
                run_ns / steps, run_ns / steps / base);
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "hil-bench: %s\n", ex.what());
    return hil::cli::kConfigRefused;
  }
#else
  (void)scenario;
  std::printf("  (whole-run timing needs hil::runner, i.e. HIL_WITH_DDS=ON)\n");
#endif
  return hil::cli::kDone;
}

}  // namespace

int main(int argc, char** argv) {
  hil::cli::Program p("hil-bench", "hil-bench: the cost of each steering law, controller step and plant step, and "
                                   "of a whole run in process, as ratios to an Eigen SVD of the same Jacobian");
  std::string scenario = default_scenario();
  p.app()
      .add_option("scenario", scenario, "the scenario timed as a whole run")
      ->capture_default_str()
      ->type_name("SCENARIO.yaml");
  // --help, --version and a bad argument end here.
  if (const auto exit = p.parse(argc, argv)) return *exit;
  return hil::cli::guarded("hil-bench", [&] { return run_benchmarks(scenario); });
}
