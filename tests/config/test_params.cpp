// hil::config params: one declaration per field read from YAML, checked in code and
// described for the tables, on a toy struct holding every kind of declaration.
#include "hil/config/params.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace {

using hil::config::Document;
using hil::config::Issue;
using hil::config::Names;
using hil::config::Named;
using hil::config::Opt;
using hil::config::Row;
using hil::config::Size;
using hil::config::Visitor;
namespace units = hil::config::units;

enum class Mode { kFast, kSlow };
constexpr Named<Mode> kModeTable[] = {{Mode::kFast, "fast"}, {Mode::kSlow, "slow"}};
constexpr Names<Mode> kModes{kModeTable};

struct Item {
  double t_s = 0.0;
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
};

struct Toy {
  double rate = 50.0 * units::kDeg;
  std::optional<double> from_s;
  int count = 4;
  bool on = true;
  std::string name = "toy";
  std::vector<std::string> tags;
  Mode mode = Mode::kFast;
  bool has_alt = false;
  Mode alt = Mode::kSlow;
  std::string transport = "loopback";
  Eigen::Vector4d q{1, 0, 0, 0};
  Eigen::VectorXd per = Eigen::VectorXd::Zero(4);
  Eigen::VectorXd maybe;
  double lo = -180 * units::kDeg, hi = 180 * units::kDeg;
  Eigen::Matrix3d J = Eigen::Matrix3d::Identity();
  double slow_gain = 2.0;
  bool extra = false;
  double extra_k = 1.0;
  std::vector<Item> items;
  Eigen::Vector2d where = Eigen::Vector2d::Zero();
};

void visit(Visitor& v, Toy& p) {
  v.section("toy", "a toy section", [&] {
    v.number("rate_deg_s", p.rate, {1e-9, 1e5}, units::deg_s, "a rate with degrees in the file");
    v.number("from_s", p.from_s, {0.0, 1e9}, "s", "optional start");
    v.integer("count", p.count, {3, 16}, "number of things N");
    v.boolean("on", p.on, "switch");
    v.text("name", p.name, "name in reports");
    v.texts("tags", p.tags, "free tags");
    v.choice("mode", p.mode, kModes, "how fast");
    v.choice("alt", p.has_alt, p.alt, kModes, "optional second mode");
    v.choice("transport", p.transport, {"loopback", "network"}, "a string choice");
    v.vector("q", p.q, Size::exactly(4), {-1.0, 1.0}, "-", "unit quaternion", Opt::unit_vector(1e-6));
    v.vector("per_deg", p.per, Size::named(static_cast<std::size_t>(p.count), "N"), {-360.0, 360.0}, units::deg,
             "one per thing", Opt::shown_as("N zeros"));
    v.vector("maybe", p.maybe, Size::named(static_cast<std::size_t>(p.count), "N").or_empty(), {}, "-",
             "optional per thing");
    v.interval("limits_deg", p.lo, p.hi, {-1e6, 1e6}, units::deg, "soft limits");
    v.inertia("inertia_kgm2", p.J, {-1e9, 1e9}, "kg m^2", "inertia");
    v.when(p.mode == Mode::kSlow, "mode", "slow", [&] {
      v.number("slow_gain", p.slow_gain, {0.0, 10.0}, "-", "gain of the slow mode");
    });
    v.optional_section(
        "extra", "present: the extra feature is on",
        [&] { v.number("k", p.extra_k, {0.0, 5.0}, "-", "extra gain"); }, &p.extra);
    v.list<Item>("items", p.items, Size::between(0, 3), "timed items", [&](Item& it) {
      v.number("t_s", it.t_s, {0.0, 1e9}, "s", "time", Opt::req());
      v.one_of("where", [&] {
        v.vector("xy", it.xy, Size::exactly(2), {-10.0, 10.0}, "m", "position");
        v.vector_into("polar", Size::exactly(2), {-1e3, 1e3}, "-", "radius, angle (rad)",
                      [&](const Eigen::VectorXd& ra) { it.xy = Eigen::Vector2d(ra[0] * std::cos(ra[1]), ra[0] * std::sin(ra[1])); });
      });
    });
  });
}

Toy load(const std::string& yaml, std::vector<Issue>* issues = nullptr) {
  const auto doc = Document::parse(yaml, "toy.yaml");
  Toy t;
  hil::config::read(doc.root(), visit, t);
  if (issues) *issues = doc.issues();
  else
    for (const auto& i : doc.issues()) ADD_FAILURE() << i.str();
  return t;
}

std::vector<std::string> strs(const std::vector<Issue>& v) {
  std::vector<std::string> out;
  for (const auto& i : v) out.push_back(i.str());
  return out;
}

}  // namespace

TEST(params, AbsentKeysKeepTheDefaultsBitForBit) {
  const Toy t = load("toy: {}\n");
  const Toy d;
  EXPECT_EQ(t.rate, d.rate);  // never divided and multiplied back
  EXPECT_EQ(t.lo, d.lo);
  EXPECT_FALSE(t.from_s);
  EXPECT_FALSE(t.has_alt);
  EXPECT_FALSE(t.extra);
  EXPECT_TRUE(t.items.empty());
  EXPECT_EQ(t.maybe.size(), 0);
}

TEST(params, ReadsEveryKindAndScalesToTheUnitInside) {
  const Toy t = load(R"(toy:
  rate_deg_s: 30
  from_s: 2
  count: 3
  on: false
  name: x
  tags: [a, b]
  mode: slow
  alt: fast
  transport: network
  q: [0, 1, 0, 0.0000001]
  per_deg: [90, 0, -90]
  maybe: [1, 2, 3]
  limits_deg: [-10, 20]
  inertia_kgm2: [1, 0.1, 0, 0.1, 2, 0, 0, 0, 3]
  slow_gain: 3
  extra: {k: 4}
  items:
    - {t_s: 1, xy: [1, 2]}
    - {t_s: 2, polar: [2, 0]}
)");
  EXPECT_EQ(t.rate, 30 * units::kDeg);
  EXPECT_EQ(*t.from_s, 2.0);
  EXPECT_EQ(t.count, 3);
  EXPECT_FALSE(t.on);
  EXPECT_EQ(t.name, "x");
  EXPECT_EQ(t.tags, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(t.mode, Mode::kSlow);
  EXPECT_TRUE(t.has_alt);
  EXPECT_EQ(t.alt, Mode::kFast);
  EXPECT_EQ(t.transport, "network");
  EXPECT_DOUBLE_EQ(t.q.norm(), 1.0);  // within 1e-6: normalised
  EXPECT_EQ(t.per, Eigen::Vector3d(90 * units::kDeg, 0, -90 * units::kDeg));
  EXPECT_EQ(t.maybe.size(), 3);
  EXPECT_EQ(t.lo, -10 * units::kDeg);
  EXPECT_EQ(t.hi, 20 * units::kDeg);
  EXPECT_EQ(t.J(0, 1), 0.1);
  EXPECT_EQ(t.J(2, 2), 3.0);
  EXPECT_EQ(t.slow_gain, 3.0);
  EXPECT_TRUE(t.extra);
  EXPECT_EQ(t.extra_k, 4.0);
  ASSERT_EQ(t.items.size(), 2u);
  EXPECT_EQ(t.items[0].xy, Eigen::Vector2d(1, 2));
  EXPECT_EQ(t.items[1].xy, Eigen::Vector2d(2, 0));
}

TEST(params, EveryProblemIsRecordedWithFileKeyExpectedFound) {
  std::vector<Issue> issues;
  const Toy t = load(R"(toy:
  rate_deg_s: 0
  count: 17
  mode: medium
  q: [1, 1, 0, 0]
  per_deg: [1, 2]
  limits_deg: [10, -10]
  inertia_kgm2: [1, 2, 3, 4]
  slow_gain: 1
  items:
    - {xy: [0, 0]}
    - {t_s: 1, xy: [0, 0], polar: [1, 0]}
)",
                     &issues);
  EXPECT_EQ(strs(issues), (std::vector<std::string>{
                              "toy.yaml: toy.rate_deg_s: expected number in [1e-09, 100000] deg/s, found 0",
                              "toy.yaml: toy.count: expected integer in [3, 16], found 17",
                              "toy.yaml: toy.mode: expected one of fast | slow, found 'medium'",
                              "toy.yaml: toy.q: expected a unit quaternion (norm 1 +- 1e-06), found norm 1.41421356237",
                              "toy.yaml: toy.per_deg: expected 4 numbers in [-360, 360] deg, found 2",
                              "toy.yaml: toy.limits_deg: expected [min, max] with min < max, found [10, -10]",
                              "toy.yaml: toy.inertia_kgm2: expected 3 (diagonal) or 9 (row-major) numbers, found 4 numbers",
                              "toy.yaml: toy.slow_gain: expected no slow_gain unless mode is slow, found slow_gain given while mode is not slow",
                              "toy.yaml: toy.items[0].t_s: expected number in [0, 1000000000] s, found missing",
                              "toy.yaml: toy.items[1].xy: expected exactly one of xy or polar, found both",
                          }));
  // Refused values keep the defaults, so the struct stays usable.
  EXPECT_EQ(t.rate, Toy{}.rate);
  EXPECT_EQ(t.count, 4);
  EXPECT_EQ(t.q, Toy{}.q);
}

TEST(params, AStructBuiltInCodeIsCheckedAgainstTheSameDeclarations) {
  Toy t;
  EXPECT_TRUE(hil::config::check(visit, t).empty());
  t.rate = 0.0;
  t.count = 2;
  t.per = Eigen::VectorXd::Zero(3);
  t.q = Eigen::Vector4d(1, 1, 0, 0);
  t.lo = 1.0;
  t.hi = -1.0;
  t.J(1, 1) = std::nan("");
  t.mode = static_cast<Mode>(7);
  t.items = {Item{-1.0, Eigen::Vector2d(0, 20)}};
  t.extra_k = 9.0;  // checked although the extra section is off
  EXPECT_EQ(strs(hil::config::check(visit, t)),
            (std::vector<std::string>{
                "expected number in [1e-09, 100000] deg/s, got 0 (toy.rate_deg_s)",
                "expected integer in [3, 16], got 2 (toy.count)",
                "expected one of fast | slow, got a value outside the table (toy.mode)",
                "expected a unit quaternion (norm 1 +- 1e-06), got norm 1.41421356237 (toy.q)",
                "expected 2 numbers in [-360, 360] deg, got 3 numbers (toy.per_deg)",
                "expected [min, max] with min < max, got [57.2957795131, -57.2957795131] (toy.limits_deg)",
                "expected 3 (diagonal) or 9 (row-major) numbers in [-1000000000, 1000000000] kg m^2, got [1, 0, 0, "
                "0, nan, 0, 0, 0, 1] (row-major) (toy.inertia_kgm2)",
                "expected number in [0, 5], got 9 (toy.extra.k)",
                "expected number in [0, 1000000000] s, got -1 (toy.items[0].t_s)",
                "expected number in [-10, 10] m, got 20 (toy.items[0].xy[1])",
            }));
  // A prefix places the keys of a struct visited inside another.
  const auto nested = hil::config::check(visit, t, "outer");
  EXPECT_EQ(nested.front().key, "outer.toy.rate_deg_s");
}

TEST(params, DescribesEveryKeyForTheTables) {
  const auto rows = hil::config::describe(visit, Toy{});
  std::vector<std::string> paths;
  for (const auto& r : rows) paths.push_back(r.path);
  EXPECT_EQ(paths, (std::vector<std::string>{"toy", "toy.rate_deg_s", "toy.from_s", "toy.count", "toy.on", "toy.name",
                                             "toy.tags", "toy.mode", "toy.alt", "toy.transport", "toy.q", "toy.per_deg",
                                             "toy.maybe", "toy.limits_deg", "toy.inertia_kgm2", "toy.slow_gain",
                                             "toy.extra", "toy.extra.k", "toy.items", "toy.items[].t_s",
                                             "toy.items[].xy", "toy.items[].polar"}));
  const auto at = [&](const std::string& p) {
    for (const auto& r : rows)
      if (r.path == p) return r;
    ADD_FAILURE() << p;
    return Row{};
  };
  EXPECT_EQ(at("toy.rate_deg_s").shown_default, "50");
  EXPECT_EQ(at("toy.rate_deg_s").unit, "deg/s");
  EXPECT_EQ(at("toy.rate_deg_s").range, "[1e-09, 100000]");
  EXPECT_EQ(at("toy.per_deg").shown_default, "N zeros");
  EXPECT_EQ(at("toy.per_deg").range, "N numbers in [-360, 360]");
  EXPECT_EQ(at("toy.mode").range, "fast \\| slow");
  EXPECT_EQ(at("toy.alt").shown_default, "none");
  EXPECT_EQ(at("toy.slow_gain").condition, "mode: slow");
  EXPECT_EQ(at("toy.items[].t_s").shown_default, "required");
  EXPECT_EQ(at("toy.items[].xy").one_of, "xy | polar");
  EXPECT_EQ(at("toy.items[].xy").shown_default, "required (one of)");
  EXPECT_EQ(at("toy.inertia_kgm2").value_yaml, "[1, 1, 1]");
  EXPECT_EQ(at("toy.limits_deg").value_yaml, "[-180, 180]");
  const std::string md = hil::config::markdown_table(rows, "toy");
  EXPECT_EQ(md.rfind("`toy`: a toy section.\n\n| key | default | range or choices | unit | meaning |\n", 0), 0u) << md;
  EXPECT_NE(md.find("| `rate_deg_s` | 50 | [1e-09, 100000] | deg/s | a rate with degrees in the file |\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| `slow_gain` | 2 | [0, 10] | - | gain of the slow mode (only with `mode: slow`) |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("(exactly one of `xy \\| polar`)"), std::string::npos) << md;
}

namespace {

// The kinds the gateway's declarations brought: an integer that may be absent, an
// integer in decimal or 0x hex, +inf as "ideal" from code, a list absent or of N entries.
struct Drive {
  std::optional<int> cmg;  // none: the drive's own index
  int unit_id = 1;
};

struct Bus {
  int address = 0x6040;
  double accel = 100.0;
  std::vector<Drive> drives;
};

void visit_bus(Visitor& v, Bus& b) {
  v.section("bus", "a toy bus", [&] {
    v.integer("address", b.address, {-1, 0xFFFF}, "a register address", Opt::hex_or_decimal());
    v.number("accel", b.accel, {1e-9, std::numeric_limits<double>::infinity()}, "-", "a limit",
             Opt::infinite_is_ideal());
    v.list<Drive>("drives", b.drives, Size::named(3, "N").or_empty(), "one per drive", [&](Drive& d) {
      v.integer("cmg", d.cmg, {1, 16}, "the CMG it moves", Opt::shown_as("drive i"));
      v.integer("unit_id", d.unit_id, {0, 247}, "its address");
    });
  });
}

Bus load_bus(const std::string& yaml, std::vector<Issue>& issues) {
  const auto doc = Document::parse(yaml, "bus.yaml");
  Bus b;
  hil::config::read(doc.root(), visit_bus, b);
  issues = doc.issues();
  return b;
}

}  // namespace

TEST(params, HexIntegersOptionalIntegersAndListsOfNOrNone) {
  std::vector<Issue> issues;
  Bus b = load_bus("bus: {}\n", issues);
  EXPECT_TRUE(issues.empty()) << strs(issues).front();
  EXPECT_EQ(b.address, 0x6040);
  EXPECT_TRUE(b.drives.empty());  // absent: no entries, no refusal
  b = load_bus("bus: {address: 0x2000, drives: [{cmg: 2}, {unit_id: 7}, {}]}\n", issues);
  EXPECT_TRUE(issues.empty()) << strs(issues).front();
  EXPECT_EQ(b.address, 0x2000);
  ASSERT_EQ(b.drives.size(), 3u);
  EXPECT_EQ(b.drives[0].cmg, 2);
  EXPECT_FALSE(b.drives[1].cmg);
  EXPECT_EQ(b.drives[1].unit_id, 7);
  b = load_bus("bus: {address: 8194}\n", issues);
  EXPECT_EQ(b.address, 8194);
  // Refused with the numbers as written.
  load_bus("bus: {address: 0x1FFFF, drives: [{cmg: 17}, {}], accel: .inf}\n", issues);
  EXPECT_EQ(strs(issues), (std::vector<std::string>{
                              "bus.yaml: bus.address: expected integer in [-1, 65535] (decimal or 0x hex), found 0x1FFFF",
                              "bus.yaml: bus.accel: expected finite number >= 1e-09, found .inf",
                              "bus.yaml: bus.drives: expected 3 mappings, found 2",
                              "bus.yaml: bus.drives[0].cmg: expected integer in [1, 16], found 17",
                          }));
  load_bus("bus: {address: twelve}\n", issues);
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].found, "'twelve'");
}

TEST(params, InfinityIsIdealFromCodeAndAbsentOptionalIntegersAreNotChecked) {
  Bus b;
  b.accel = std::numeric_limits<double>::infinity();
  b.drives.resize(3);
  EXPECT_TRUE(hil::config::check(visit_bus, b).empty());
  b.accel = -std::numeric_limits<double>::infinity();
  b.drives[1].cmg = 0;
  b.address = 70000;
  EXPECT_EQ(strs(hil::config::check(visit_bus, b)),
            (std::vector<std::string>{"expected integer in [-1, 65535], got 70000 (bus.address)",
                                      "expected finite number >= 1e-09, got -inf (bus.accel)",
                                      "expected integer in [1, 16], got 0 (bus.drives[1].cmg)"}));
  b.drives.resize(2);
  b.drives[1].cmg.reset();
  b.address = 0x6040;
  b.accel = 1.0;
  EXPECT_EQ(strs(hil::config::check(visit_bus, b)),
            (std::vector<std::string>{"expected 3 mappings, got 2 mappings (bus.drives)"}));
}

TEST(params, TheTablesShowHexDefaultsAndNoneForAbsentOptionalIntegers) {
  const auto rows = hil::config::describe(visit_bus, Bus{});
  const auto at = [&](const std::string& path) {
    for (const auto& r : rows)
      if (r.path == path) return r;
    ADD_FAILURE() << "no row " << path;
    return Row{};
  };
  EXPECT_EQ(at("bus.address").shown_default, "0x6040");
  EXPECT_EQ(at("bus.address").range, "[-1, 65535], decimal or 0x hex");
  EXPECT_EQ(at("bus.drives").shown_default, "none");
  EXPECT_EQ(at("bus.drives").range, "none or N mappings");
  EXPECT_EQ(at("bus.drives[].cmg").shown_default, "drive i");
  EXPECT_EQ(at("bus.drives[].unit_id").shown_default, "1");
}
