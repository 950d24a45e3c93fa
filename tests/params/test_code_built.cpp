// A params struct built in code, with any one declared number out of its range, is
// refused by its core's constructor (or its check function) naming the YAML key and the
// number: generated from the declarations, like the file tests beside it.
#include "hil/controller/controller.hpp"
#include "hil/core/cluster.hpp"
#include "hil/gateway/backends.hpp"
#include "hil/plant/plant.hpp"
#include "hil/run/dds_config.hpp"
#include "hil/run/run_config.hpp"
#include "hil/runner/figures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace {

using hil::config::Issue;
using hil::config::Opt;
using hil::config::Range;
using hil::config::Row;
using hil::config::Size;
using hil::config::Unit;

std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

std::string num(double v) {
  std::ostringstream o;
  o.precision(12);
  o << v;
  return o.str();
}

// Sets the declared field at `path` ("controller.kp"; a vector's first number) to
// `value` in the key's unit, or the choice at `path` to the name `value`.
class Poke final : public hil::config::Visitor {
 public:
  Poke(std::string path, std::string value) : target_(std::move(path)), value_(std::move(value)) { path_.push_back(""); }
  bool hit = false;

 protected:
  void do_number(const char* key, double& x, Range, const Unit& u, const char*, const Opt&) override {
    if (mine(key)) x = std::stod(value_) * u.scale;
  }
  void do_optional_number(const char* key, std::optional<double>& x, Range, const Unit& u, const char*) override {
    if (mine(key)) x = std::stod(value_) * u.scale;
  }
  void do_integer(const char* key, std::int64_t& x, Range, const char*, const Opt&) override {
    if (mine(key)) x = std::stoll(value_);
  }
  void do_optional_integer(const char* key, std::optional<std::int64_t>& x, Range, const char*, const Opt&) override {
    if (mine(key)) x = std::stoll(value_);
  }
  void do_boolean(const char*, bool&, const char*) override {}
  void do_text(const char*, std::string&, const char*, const Opt&) override {}
  void do_texts(const char*, std::vector<std::string>&, const char*) override {}
  void do_choice(const char* key, std::size_t& index, const std::vector<std::string>& names, const char*, const Opt&,
                 bool* present) override {
    if (!mine(key)) return;
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == value_) index = i;
    if (present) *present = true;
  }
  void do_vector(const char* key, Eigen::VectorXd& x, Size, Range, const Unit& u, const char*, const Opt&) override {
    if (mine(key) && x.size() > 0) x[0] = std::stod(value_) * u.scale;
  }
  void do_vector_into(const char*, Size, Range, const Unit&, const char*,
                      const std::function<void(const Eigen::VectorXd&)>&) override {}
  void do_interval(const char* key, double& lo, double&, Range, const Unit& u, const char*) override {
    if (mine(key)) lo = std::stod(value_) * u.scale;
  }
  void do_inertia(const char* key, Eigen::Matrix3d& J, Range, const Unit& u, const char*) override {
    if (mine(key)) J(0, 0) = std::stod(value_) * u.scale;
  }
  void do_section(const char* key, const char*, bool, bool*, const std::function<void()>& body) override {
    path_.push_back(join(path_.back(), key));
    body();
    path_.pop_back();
  }
  void do_list(const char* key, const char*, Size, std::size_t& count, const std::function<void(std::size_t)>&,
               const std::function<void(std::size_t)>& element) override {
    path_.push_back(join(path_.back(), key) + "[]");
    if (count > 0) element(0);
    path_.pop_back();
  }
  void do_when(bool, const char*, const char*, const std::function<void()>& body) override { body(); }
  void do_one_of(const char*, const std::function<void()>& body) override { body(); }

 private:
  bool mine(const char* key) {
    const bool m = join(path_.back(), key) == target_;
    hit = hit || m;
    return m;
  }
  std::string target_, value_;
  std::vector<std::string> path_;
};

// A number outside the declared range (the open bound itself), or "" when unbounded.
std::string outside(const Range& b, bool integer) {
  double x = 0.0;
  if (b.min_open) x = b.min;
  else if (b.max_open) x = b.max;
  else if (std::isfinite(b.max)) x = b.max + std::max(1.0, std::abs(b.max));
  else if (std::isfinite(b.min)) x = b.min - std::max(1.0, std::abs(b.min));
  else return "";
  return integer ? std::to_string(std::llround(x)) : num(x);
}

// For every declared number of P (outside lists): P's defaults with that one number
// out of range are refused by `refusal` with the key and the number.
template <class P>
void every_number_is_refused(void (*visit)(hil::config::Visitor&, P&), const P& defaults,
                             const std::function<std::vector<Issue>(const P&)>& refusal) {
  int tested = 0;
  for (const Row& r : hil::config::describe(visit, defaults)) {
    const bool vector = r.kind == Row::Kind::kVector || r.kind == Row::Kind::kInterval;
    if (r.path.find("[]") != std::string::npos) continue;  // no entries by default
    if (r.kind != Row::Kind::kNumber && r.kind != Row::Kind::kInteger && !vector && r.kind != Row::Kind::kInertia)
      continue;
    if (vector && r.raw.empty()) continue;  // an empty vector has no number to spoil
    const std::string bad = outside(r.bounds, r.kind == Row::Kind::kInteger);
    if (bad.empty()) continue;
    P p = defaults;
    if (!r.condition_key.empty()) {
      Poke on(r.condition_key, r.condition_value);
      visit(on, p);
    }
    Poke poke(r.path, bad);
    visit(poke, p);
    ASSERT_TRUE(poke.hit) << r.path;
    const std::string key = vector ? r.path + "[0]" : r.path;
    const auto issues = refusal(p);
    bool named = false;
    for (const auto& i : issues)
      if (i.key == key && i.file.empty() && i.found.find(bad) != std::string::npos &&
          i.expected.find(r.range.empty() ? "" : r.bounds.str()) != std::string::npos)
        named = true;
    std::string all;
    for (const auto& i : issues) all += "\n  " + i.str();
    EXPECT_TRUE(named) << r.path << " = " << bad << " in code: no issue naming " << key << " and " << bad << all;
    ++tested;
  }
  EXPECT_GT(tested, 0);
}

// The issues a constructor refuses with (none if it accepts).
template <class F>
std::vector<Issue> refused_by(F construct) {
  try {
    construct();
  } catch (const hil::config::ConfigError& e) {
    return e.issues();
  }
  return {};
}

}  // namespace

TEST(CodeBuilt, DefaultsAreAccepted) {
  EXPECT_NO_THROW(hil::core::GcmgCluster{hil::core::ClusterParams{}});
  EXPECT_NO_THROW(hil::plant::make_plant(hil::plant::PlantParams{}));
  EXPECT_NO_THROW(hil::controller::make_controller(hil::controller::ControllerParams{}));
  EXPECT_TRUE(hil::check(hil::RunConfig{}).empty());
  EXPECT_TRUE(hil::dds::check(hil::dds::DdsConfig{}).empty());
  EXPECT_TRUE(hil::runner::check(hil::runner::PaperCheck{}).empty());
  EXPECT_TRUE(hil::gateway::checkGatewayParams(hil::gateway::GatewayParams{}, hil::gateway::backends()).empty());
  EXPECT_NO_THROW(hil::gateway::make_gateway(hil::gateway::GatewayParams{}));
}

TEST(CodeBuilt, ClusterConstructorRefusesEveryNumberOutOfRange) {
  every_number_is_refused<hil::core::ClusterParams>(hil::core::visit, {}, [](const hil::core::ClusterParams& p) {
    return refused_by([&] { hil::core::GcmgCluster c(p); });
  });
}

TEST(CodeBuilt, PlantConstructorRefusesEveryNumberOutOfRange) {
  every_number_is_refused<hil::plant::PlantParams>(hil::plant::visit, {}, [](const hil::plant::PlantParams& p) {
    return refused_by([&] { hil::plant::make_plant(p); });
  });
}

TEST(CodeBuilt, ControllerConstructorRefusesEveryNumberOutOfRange) {
  every_number_is_refused<hil::controller::ControllerParams>(
      hil::controller::visit, {},
      [](const hil::controller::ControllerParams& p) { return refused_by([&] { hil::controller::make_controller(p); }); });
}

TEST(CodeBuilt, GatewayRefusesEveryNumberOutOfRange) {
  // The gateway with its backend: every shared key and every backend's section.
  every_number_is_refused<hil::gateway::GatewayParams>(
      hil::gateway::visit, {},
      [](const hil::gateway::GatewayParams& p) { return refused_by([&] { hil::gateway::make_gateway(p); }); });
}

TEST(CodeBuilt, RunDdsAndExpectChecksRefuseEveryNumberOutOfRange) {
  every_number_is_refused<hil::RunConfig>(hil::visit, {}, [](const hil::RunConfig& r) { return hil::check(r); });
  every_number_is_refused<hil::dds::DdsConfig>(hil::dds::visit, {},
                                               [](const hil::dds::DdsConfig& c) { return hil::dds::check(c); });
}

TEST(CodeBuilt, TheRefusalIsOneLineWithTheKeyAndTheNumbers) {
  hil::controller::ControllerParams p;
  p.cluster.count = 3;  // the null-motion vectors still hold 4 (+1) entries
  try {
    hil::controller::make_controller(p);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "GcmgController: 2 problems: expected 4 numbers in [0, 1], got 5 numbers "
                 "(controller.null_motion.gamma); expected 3 numbers in [-10000, 10000] deg, got 4 numbers "
                 "(controller.null_motion.gimbal_target_deg)");
  }
}
