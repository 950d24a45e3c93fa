// hil::config: each kind of bad input gives one precise issue, and all issues
// of a file are listed together.
#include "hil/config/config.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <fstream>
#include <string>
#include <unistd.h>

using hil::config::ConfigError;
using hil::config::Document;
using hil::config::Issue;
using hil::config::Node;
using hil::config::Range;

namespace {

std::vector<std::string> strs(const Document& d) {
  std::vector<std::string> out;
  for (const auto& i : d.issues()) out.push_back(i.str());
  return out;
}

// The single issue of `d`, as a string ("" and a test failure otherwise).
std::string only(const Document& d) {
  const auto all = strs(d);
  EXPECT_EQ(all.size(), 1u) << ::testing::PrintToString(all);
  return all.empty() ? "" : all.front();
}

}  // namespace

// ------------------------------------------------------------ good input

TEST(config, ReadsEveryKindOfValue) {
  auto d = Document::parse(R"(
run:
  dt_s: 0.01
  steps: 2000
  lockstep: true
  name: roll90
  clock: lockstep
  q0: [1.0, 0, 0, 0]
  omega: [0.5, -1e-3, .25]
  tags: [a, b]
)",
                           "t.yaml");
  auto run = d.root().child("run");
  EXPECT_TRUE(run.present());
  EXPECT_EQ(run.path(), "run");
  EXPECT_DOUBLE_EQ(run.number("dt_s", {1e-6, 1.0}, "s"), 0.01);
  EXPECT_EQ(run.integer("steps", {1, 1e6}), 2000);
  EXPECT_TRUE(run.boolean("lockstep"));
  EXPECT_EQ(run.text("name"), "roll90");
  EXPECT_EQ(run.choice("clock", {"lockstep", "realtime"}), "lockstep");
  EXPECT_EQ(run.numbers("q0", 4, 4), (std::vector<double>{1, 0, 0, 0}));
  const Eigen::VectorXd w = run.vector("omega", 3);
  ASSERT_EQ(w.size(), 3);
  EXPECT_DOUBLE_EQ(w(1), -1e-3);
  EXPECT_DOUBLE_EQ(w(2), 0.25);
  EXPECT_EQ(run.texts("tags", {}), (std::vector<std::string>{"a", "b"}));
  EXPECT_TRUE(d.issues().empty()) << ::testing::PrintToString(strs(d));
  EXPECT_NO_THROW(d.finish());
}

TEST(config, DefaultsForMissingKeysAreSilent) {
  auto d = Document::parse("plant: {}\n");
  auto p = d.root().child("plant");
  EXPECT_DOUBLE_EQ(p.number("dt_s", 0.02, {0, 1}, "s"), 0.02);
  EXPECT_EQ(p.integer("substeps", 3), 3);
  EXPECT_FALSE(p.boolean("verbose", false));
  EXPECT_EQ(p.text("name", "x"), "x");
  EXPECT_EQ(p.choice("integrator", "rk4", {"rk4", "euler"}), "rk4");
  EXPECT_EQ(p.numbers("g", {1, 2}, 2, 2), (std::vector<double>{1, 2}));
  EXPECT_EQ(p.vector("w", Eigen::Vector3d(1, 2, 3)), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(p.texts("t", {"a"}), (std::vector<std::string>{"a"}));
  EXPECT_TRUE(d.issues().empty()) << ::testing::PrintToString(strs(d));
}

TEST(config, BadValueWithDefaultIsStillAnIssue) {
  auto d = Document::parse("dt_s: -3\n", "f.yaml");
  EXPECT_DOUBLE_EQ(d.root().number("dt_s", 0.5, {0, 10}, "s"), 0.5);
  EXPECT_EQ(only(d), "f.yaml: dt_s: expected number in [0, 10] s, found -3");
}

TEST(config, NodesAreCheapCopiesSharingState) {
  auto d = Document::parse("a: {x: 1}\n");
  const Node a = d.root().child("a");
  const Node copy = a;  // NOLINT: the copy is the point
  EXPECT_DOUBLE_EQ(copy.number("x"), 1.0);
  EXPECT_TRUE(d.issues().empty());  // read through the copy counts
}

TEST(config, HasDoesNotMarkRead) {
  auto d = Document::parse("a: 1\n", "f");
  EXPECT_TRUE(d.root().has("a"));
  EXPECT_FALSE(d.root().has("b"));
  EXPECT_EQ(only(d), "f: a: expected a known key, found unknown key");
}

// ------------------------------------------------------------ one issue each

TEST(config, MissingRequiredKey) {
  auto d = Document::parse("plant: {}\n", "f.yaml");
  EXPECT_DOUBLE_EQ(d.root().child("plant").number("dt_s", {0, 10}, "s"), 0.0);
  EXPECT_EQ(only(d), "f.yaml: plant.dt_s: expected number in [0, 10] s, found missing");
}

TEST(config, MissingRequiredSection) {
  auto d = Document::parse("{}\n", "f");
  auto p = d.root().child("plant");
  EXPECT_FALSE(p.present());
  p.number("dt_s");  // cascade suppressed: the section is already reported
  p.child("deeper").integer("n");
  EXPECT_EQ(only(d), "f: plant: expected a mapping, found missing");
}

TEST(config, WrongTypes) {
  auto d = Document::parse(R"(
a: abc
b: [1, 2]
c: {x: 1}
d: 1.5
e: ~
)",
                           "f");
  auto r = d.root();
  r.number("a");
  r.number("b");
  r.number("c");
  r.child("d");
  r.text("e");
  EXPECT_EQ(strs(d), (std::vector<std::string>{
                         "f: a: expected number, found 'abc'",
                         "f: b: expected number, found a sequence",
                         "f: c: expected number, found a mapping",
                         "f: d: expected a mapping, found 1.5",
                         "f: e: expected a string, found null",
                     }));
}

TEST(config, OutOfRange) {
  auto d = Document::parse("a: -3\nb: 11\nc: 0\nn: 9\n", "f");
  auto r = d.root();
  EXPECT_DOUBLE_EQ(r.number("a", {0, 10}, "s"), 0.0);
  r.number("b", {0, 10}, "s");
  r.number("c", {1e-6, std::numeric_limits<double>::infinity()}, "s");
  r.integer("n", {1, 8});
  EXPECT_EQ(strs(d), (std::vector<std::string>{
                         "f: a: expected number in [0, 10] s, found -3",
                         "f: b: expected number in [0, 10] s, found 11",
                         "f: c: expected number >= 1e-06 s, found 0",
                         "f: n: expected integer in [1, 8], found 9",
                     }));
}

TEST(config, RangeBoundsAreInclusive) {
  auto d = Document::parse("a: 0\nb: 10\n");
  EXPECT_DOUBLE_EQ(d.root().number("a", {0, 10}), 0.0);
  EXPECT_DOUBLE_EQ(d.root().number("b", {0, 10}), 10.0);
  EXPECT_TRUE(d.issues().empty());
}

TEST(config, QuotedNumberIsAString) {
  auto d = Document::parse("a: \"1.5\"\nb: '2'\n", "f");
  EXPECT_DOUBLE_EQ(d.root().number("a", 7.0), 7.0);
  d.root().integer("b");
  EXPECT_EQ(strs(d), (std::vector<std::string>{
                         "f: a: expected number, found '1.5' (quoted, so a string)",
                         "f: b: expected integer, found '2' (quoted, so a string)",
                     }));
}

TEST(config, NonIntegralInteger) {
  auto d = Document::parse("n: 2.5\nm: 3.0\nk: 99999999999999999999\n", "f");
  EXPECT_EQ(d.root().integer("n", 4), 4);
  d.root().integer("m");
  d.root().integer("k");
  EXPECT_EQ(strs(d), (std::vector<std::string>{
                         "f: n: expected integer, found 2.5",
                         "f: m: expected integer, found 3.0",
                         "f: k: expected integer, found 99999999999999999999",
                     }));
}

TEST(config, IntegerAcceptsSigns) {
  auto d = Document::parse("a: -4\nb: +4\n");
  EXPECT_EQ(d.root().integer("a"), -4);
  EXPECT_EQ(d.root().integer("b"), 4);
  EXPECT_TRUE(d.issues().empty());
}

TEST(config, YesNoAreNotBooleans) {
  auto d = Document::parse("a: yes\nb: no\nc: 1\nd: \"true\"\ne: false\n", "f");
  auto r = d.root();
  EXPECT_TRUE(r.boolean("a", true));
  r.boolean("b");
  r.boolean("c");
  r.boolean("d");
  EXPECT_FALSE(r.boolean("e", true));
  EXPECT_EQ(strs(d), (std::vector<std::string>{
                         "f: a: expected true or false, found 'yes'",
                         "f: b: expected true or false, found 'no'",
                         "f: c: expected true or false, found 1",
                         "f: d: expected true or false, found 'true' (quoted, so a string)",
                     }));
}

TEST(config, NonFiniteNumbersRejected) {
  auto d = Document::parse("a: .inf\nb: -.inf\nc: .nan\nd: 1e999\n", "f");
  auto r = d.root();
  for (const char* k : {"a", "b", "c", "d"}) r.number(k, 1.0);
  EXPECT_EQ(strs(d), (std::vector<std::string>{
                         "f: a: expected finite number, found .inf",
                         "f: b: expected finite number, found -.inf",
                         "f: c: expected finite number, found .nan",
                         "f: d: expected finite number, found 1e999",
                     }));
}

TEST(config, BadChoice) {
  auto d = Document::parse("backend: simm\n", "f");
  // The required form falls back to the first choice so callers stay on a valid branch.
  EXPECT_EQ(d.root().choice("backend", {"sim", "modbus"}), "sim");
  EXPECT_EQ(only(d), "f: backend: expected one of sim | modbus, found 'simm'");
}

TEST(config, WrongSequenceSize) {
  auto d = Document::parse("q: [1, 0]\nw: [1, 2, 3, 4, 5]\nv: 3\n", "f");
  auto r = d.root();
  EXPECT_EQ(r.numbers("q", 3, 3), (std::vector<double>(3, 0.0)));  // safe to index
  r.numbers("w", 2, 4, {0, 10}, "m");
  const Eigen::VectorXd v = r.vector("v", 3);
  EXPECT_EQ(v.size(), 3);
  EXPECT_EQ(strs(d), (std::vector<std::string>{
                         "f: q: expected 3 numbers, found 2",
                         "f: w: expected 2 to 4 numbers in [0, 10] m, found 5",
                         "f: v: expected 3 numbers, found 3 (not a sequence)",
                     }));
}

TEST(config, SequenceElementsAreCheckedWithIndex) {
  auto d = Document::parse("q: [1, x, \"2\", 20]\nt: [a, [b]]\n", "f");
  EXPECT_EQ(d.root().numbers("q", {9}, 1, 4, {0, 10}), (std::vector<double>{9}));
  d.root().texts("t", {});
  EXPECT_EQ(strs(d), (std::vector<std::string>{
                         "f: q[1]: expected number in [0, 10], found 'x'",
                         "f: q[2]: expected number in [0, 10], found '2' (quoted, so a string)",
                         "f: q[3]: expected number in [0, 10], found 20",
                         "f: t[1]: expected a string, found a sequence",
                     }));
}

TEST(config, VectorWithDefaultChecksSize) {
  auto d = Document::parse("w: [1, 2]\n", "f");
  const Eigen::VectorXd w = d.root().vector("w", Eigen::Vector3d(7, 8, 9), {}, "rad/s");
  EXPECT_EQ(w, Eigen::Vector3d(7, 8, 9));
  EXPECT_EQ(only(d), "f: w: expected 3 numbers (rad/s), found 2");
}

TEST(config, FailRecordsCrossFieldProblems) {
  auto d = Document::parse("cluster: {count: 3}\n", "f");
  auto c = d.root().child("cluster");
  if (c.integer("count") != 4) c.fail("count", "4 gimbal axes", "3");
  EXPECT_EQ(only(d), "f: cluster.count: expected 4 gimbal axes, found 3");
}

// ------------------------------------------------------------ unknown keys

TEST(config, UnknownKeysAtSeveralDepths) {
  auto d = Document::parse(R"(
run: {dt_s: 0.01, dt: 0.02}
extra: 1
gateway:
  backend: sim
  stepper:
    step_angle_deg: 1.8
    microstep: 256
  drives:
    - {id: 1, sign: 1}
    - {id: 2, sign: -1, gain: 3}
)",
                           "f");
  auto r = d.root();
  r.child("run").number("dt_s");
  auto g = r.child("gateway");
  g.choice("backend", {"sim", "modbus"});
  auto st = g.child("stepper");
  st.number("step_angle_deg");
  st.integer("microsteps", 16);
  for (const auto& dr : g.list("drives", 1, 8)) {
    dr.integer("id");
    dr.integer("sign");
  }
  EXPECT_EQ(strs(d), (std::vector<std::string>{
                         "f: run.dt: expected a known key, found unknown key",
                         "f: extra: expected a known key, found unknown key",
                         "f: gateway.stepper.microstep: expected a known key (did you mean "
                         "'microsteps'?), found unknown key",
                         "f: gateway.drives[1].gain: expected a known key, found unknown key",
                     }));
}

TEST(config, KeyReadAsScalarOrSequenceCoversItsSubtree) {
  auto d = Document::parse("a: {x: 1}\nb: [{y: 2}]\n", "f");
  d.root().number("a", 0.0);   // wrong type, reported once...
  d.root().numbers("b", {}, 0, 9);
  const auto all = strs(d);  // ...but a.x and b[0].y are not also "unknown"
  EXPECT_EQ(all, (std::vector<std::string>{
                     "f: a: expected number, found a mapping",
                     "f: b[0]: expected number, found a mapping",
                 }));
}

TEST(config, UnreadSectionIsOneUnknownKey) {
  auto d = Document::parse("a: {x: 1, y: {z: 2}}\n", "f");
  EXPECT_EQ(only(d), "f: a: expected a known key, found unknown key");
}

TEST(config, DuplicateKeysReported) {
  auto d = Document::parse("a: 1\na: 2\n", "f");
  EXPECT_DOUBLE_EQ(d.root().number("a"), 1.0);
  EXPECT_EQ(only(d), "f: a: expected each key once, found a duplicate");
}

TEST(config, IgnoreSectionsAndIgnore) {
  auto d = Document::parse(R"(
plant: {dt_s: 0.01}
controller: {kp: 1, nested: {deep: 2}}
gateway: {backend: sim}
run: {name: x, notes: {free: form}}
)",
                           "f");
  d.ignore_sections({"controller", "gateway", "not_in_file"});
  d.root().child("plant").number("dt_s");
  auto run = d.root().child("run");
  run.text("name");
  run.ignore("notes");
  EXPECT_TRUE(d.issues().empty()) << ::testing::PrintToString(strs(d));
}

// ------------------------------------------------------------ structure

TEST(config, OptionalChildMissing) {
  auto d = Document::parse("a: 1\n", "f");
  auto o = d.root().optional_child("null_motion");
  EXPECT_FALSE(o.present());
  EXPECT_EQ(o.path(), "null_motion");
  EXPECT_DOUBLE_EQ(o.number("kappa", 1.5), 1.5);
  EXPECT_EQ(o.optional_child("inner").integer("n", 2), 2);
  EXPECT_TRUE(o.numbers("g", {}, 0, 5).empty());
  d.root().number("a");
  EXPECT_TRUE(d.issues().empty());
  o.number("required_kappa");  // a required key under an absent optional section
  EXPECT_EQ(only(d), "f: null_motion.required_kappa: expected number, found missing");
}

TEST(config, OptionalChildPresent) {
  auto d = Document::parse("nm: {kappa: 2, typo: 1}\n", "f");
  auto o = d.root().optional_child("nm");
  EXPECT_TRUE(o.present());
  EXPECT_DOUBLE_EQ(o.number("kappa", 1.0), 2.0);
  EXPECT_EQ(only(d), "f: nm.typo: expected a known key, found unknown key");
}

TEST(config, OptionalChildWrongType) {
  auto d = Document::parse("nm: [1]\n", "f");
  auto o = d.root().optional_child("nm");
  EXPECT_FALSE(o.present());
  o.number("kappa");  // suppressed: the section itself is reported
  EXPECT_EQ(only(d), "f: nm: expected a mapping, found a sequence");
}

TEST(config, ListOfMappingsWithIndexedPaths) {
  auto d = Document::parse(R"(
drives:
  - {id: 1, sign: 1}
  - {id: 2, sign: 2}
  - 7
  - {id: 4}
)",
                           "f");
  auto ds = d.root().list("drives", 4, 4);
  ASSERT_EQ(ds.size(), 4u);
  EXPECT_EQ(ds[1].path(), "drives[1]");
  EXPECT_FALSE(ds[2].present());
  for (const auto& dr : ds) {
    dr.integer("id");
    dr.choice("sign", {"1", "-1"});
  }
  EXPECT_EQ(strs(d), (std::vector<std::string>{
                         "f: drives[2]: expected a mapping, found 7",
                         "f: drives[1].sign: expected one of 1 | -1, found 2",
                         "f: drives[3].sign: expected one of 1 | -1, found missing",
                     }));
}

TEST(config, ListSizeAndType) {
  auto d = Document::parse("a: [{x: 1}]\nb: [{x: 1}, {x: 2}, {x: 3}]\nc: {x: 1}\n", "f");
  auto r = d.root();
  auto a = r.list("a", 2, 2);
  ASSERT_EQ(a.size(), 2u);  // filled up to size_min so indexing is safe
  EXPECT_TRUE(a[0].present());
  EXPECT_FALSE(a[1].present());
  for (const auto& n : a) n.number("x");
  auto b = r.list("b", 1, 2);
  ASSERT_EQ(b.size(), 2u);  // cut to size_max
  for (const auto& n : b) n.number("x");
  EXPECT_EQ(r.list("c", 1, 3).size(), 1u);
  EXPECT_EQ(r.list("missing", 0, 3).size(), 0u);
  EXPECT_EQ(strs(d), (std::vector<std::string>{
                         "f: a: expected 2 mappings, found 1",
                         "f: b: expected 1 to 2 mappings, found 3",
                         "f: c: expected 1 to 3 mappings, found a mapping",
                         "f: missing: expected at most 3 mappings, found missing",
                     }));
}

// ------------------------------------------------------------ all at once

TEST(config, ListsEveryProblemInOrderUnknownLast) {
  auto d = Document::parse(R"(
zzz_unknown: 1
run: {dt_s: abc, clock: fast}
spacecraft: {inertia_kgm2: [1, 1]}
)",
                           "s.yaml");
  auto r = d.root();
  auto run = r.child("run");
  run.number("dt_s", {1e-6, 1}, "s");
  run.choice("clock", {"lockstep", "realtime"});
  run.number("duration_s");
  r.child("spacecraft").vector("inertia_kgm2", 3, {0, 1e3});
  r.child("plant");
  const std::vector<std::string> want = {
      "s.yaml: run.dt_s: expected number in [1e-06, 1] s, found 'abc'",
      "s.yaml: run.clock: expected one of lockstep | realtime, found 'fast'",
      "s.yaml: run.duration_s: expected number, found missing",
      "s.yaml: spacecraft.inertia_kgm2: expected 3 numbers in [0, 1000], found 2",
      "s.yaml: plant: expected a mapping, found missing",
      "s.yaml: zzz_unknown: expected a known key, found unknown key",
  };
  EXPECT_EQ(strs(d), want);
  try {
    d.finish();
    FAIL() << "finish() accepted a bad file";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.issues().size(), want.size());
    std::string msg = "configuration refused (6 problems):";
    for (const auto& w : want) msg += "\n" + w;
    EXPECT_EQ(std::string(e.what()), msg);
  }
}

TEST(config, IssuesIsRepeatable) {
  auto d = Document::parse("x: 1\n");
  EXPECT_EQ(d.issues().size(), 1u);
  EXPECT_EQ(d.issues().size(), 1u);  // unknown keys are computed, not accumulated
}

// ------------------------------------------------------------ files

TEST(config, UnparsableText) {
  try {
    Document::parse("a: [1, 2\nb: 3\n", "bad.yaml");
    FAIL() << "parsed a broken file";
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.issues().size(), 1u);
    const std::string s = e.issues()[0].str();
    EXPECT_EQ(s.rfind("bad.yaml: expected valid YAML, found a syntax error at line ", 0), 0u) << s;
    EXPECT_NE(s.find(", column "), std::string::npos) << s;
    EXPECT_NE(std::string(e.what()).find("configuration refused (1 problem):\n" + s),
              std::string::npos)
        << e.what();
  }
}

TEST(config, MissingFile) {
  try {
    Document::load("/nonexistent/dir/x.yaml");
    FAIL() << "loaded a missing file";
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.issues().size(), 1u);
    EXPECT_EQ(e.issues()[0].str(),
              "/nonexistent/dir/x.yaml: expected a readable YAML file, found cannot open: "
              "No such file or directory");
  }
}

TEST(config, DirectoryIsNotAFile) {
  EXPECT_THROW(Document::load("/tmp"), ConfigError);
}

TEST(config, LoadsFileAndNamesItInIssues) {
  char tmpl[] = "/tmp/hil_config_testXXXXXX";
  const int fd = mkstemp(tmpl);
  ASSERT_GE(fd, 0);
  close(fd);
  const std::string path = tmpl;
  {
    std::ofstream f(path);
    f << "# comment\nplant:\n  dt_s: 0.01\n  substep: 2\n";
  }
  auto d = Document::load(path);
  EXPECT_EQ(d.file(), path);
  auto p = d.root().child("plant");
  EXPECT_DOUBLE_EQ(p.number("dt_s"), 0.01);
  EXPECT_EQ(p.integer("substeps", 1), 1);
  EXPECT_EQ(only(d), path + ": plant.substep: expected a known key (did you mean 'substeps'?), "
                            "found unknown key");
  std::remove(path.c_str());
}

TEST(config, EmptyFileIsEmptyMapping) {
  auto d = Document::parse("", "e");
  EXPECT_TRUE(d.root().present());
  EXPECT_DOUBLE_EQ(d.root().number("a", 2.0), 2.0);
  d.root().integer("n");
  EXPECT_EQ(only(d), "e: n: expected integer, found missing");
}

TEST(config, TopLevelMustBeMapping) {
  auto d = Document::parse("- 1\n- 2\n", "f");
  EXPECT_FALSE(d.root().present());
  d.root().number("a");  // suppressed
  EXPECT_EQ(only(d), "f: expected a mapping at the top level, found a sequence");
}

TEST(config, SeveralDocumentsRefused) {
  auto d = Document::parse("a: 1\n---\nb: 2\n", "f");
  d.root().number("a");
  EXPECT_EQ(only(d), "f: expected one YAML document, found 2 (separated by ---)");
}

TEST(config, ScenarioFileReadsCleanlyWhereUsed) {
  // The shipped scenario must at least parse; each process checks its own sections.
  const std::string path = std::string(HIL_SOURCE_DIR) + "/scenarios/gcmg_roll90.yaml";
  auto d = Document::load(path);
  auto sc = d.root().child("spacecraft");
  EXPECT_EQ(sc.vector("q0", 4, {-1, 1}).size(), 4);
  auto nm = d.root().child("controller").optional_child("null_motion");
  EXPECT_DOUBLE_EQ(nm.number("kappa", 0.0), 1.0);
  for (const auto& t : d.root().child("controller").list("targets", 1, 100))
    EXPECT_DOUBLE_EQ(t.number("t_s", {0, 1e6}, "s"), 2.0);
  for (const auto& i : d.issues()) EXPECT_EQ(i.found, "unknown key") << i.str();
}

// ------------------------------------------------------------ input limits (issue 11)

namespace {

// The one issue a refused load or parse carries.
Issue refusal_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.issues().size(), 1u) << e.what();
    if (!e.issues().empty()) return e.issues().front();
  }
  ADD_FAILURE() << "accepted";
  return {};
}

std::string temp_file(const std::string& text) {
  char tmpl[] = "/tmp/hil_config_limitXXXXXX";
  const int fd = mkstemp(tmpl);
  EXPECT_GE(fd, 0);
  close(fd);
  std::ofstream(tmpl, std::ios::binary) << text;
  return tmpl;
}

std::string nested(std::size_t depth) {  // "a: [[...[0]...]]": depth containers with the root
  return "a: " + std::string(depth - 1, '[') + "0" + std::string(depth - 1, ']') + "\n";
}

}  // namespace

TEST(configLimits, FileLargerThanTheLimitIsRefusedBeforeReading) {
  // The file of issue 11: a 46 MB list. Refused by its size, so its content is never read.
  const std::string path = temp_file("");
  std::filesystem::resize_file(path, 46u * 1024 * 1024);
  const Issue i = refusal_of([&] { Document::load(path); });
  EXPECT_EQ(i.file, path);
  EXPECT_EQ(i.key, "");
  EXPECT_EQ(i.expected, "a YAML file of at most 1 MiB (1048576 bytes)");
  EXPECT_EQ(i.found, std::to_string(46u * 1024 * 1024) + " bytes");
  std::remove(path.c_str());
  // One byte over the limit, as text, is refused the same way; the limit itself is not.
  const std::string over(hil::config::kMaxFileBytes + 1, '#');
  EXPECT_EQ(refusal_of([&] { Document::parse(over, "big.yaml"); }).found, "1048577 bytes");
  EXPECT_NO_THROW(Document::parse(std::string(hil::config::kMaxFileBytes, '#'), "limit.yaml"));
}

TEST(configLimits, UnboundedStreamIsRefusedAtTheLimit) {
  // A device has no size to check first: the read stops one byte past the limit.
  const Issue i = refusal_of([] { Document::load("/dev/zero"); });
  EXPECT_EQ(i.file, "/dev/zero");
  EXPECT_EQ(i.found, "more than 1048576 bytes");
}

TEST(configLimits, NestingDeeperThanTheLimitIsRefused) {
  EXPECT_NO_THROW(Document::parse(nested(hil::config::kMaxDepth), "ok.yaml"));
  const Issue i = refusal_of([] { Document::parse(nested(hil::config::kMaxDepth + 1), "deep.yaml"); });
  EXPECT_EQ(i.file, "deep.yaml");
  EXPECT_EQ(i.expected, "nesting at most 32 levels deep");
  EXPECT_EQ(i.key.rfind("a[0][0]", 0), 0u) << i.key;  // where it goes too deep
  EXPECT_EQ(i.found.rfind("deeper at line 1, column ", 0), 0u) << i.found;
  // A generated file 200 000 levels deep (400 kB, under the size limit): refused by
  // depth on the way down, before yaml-cpp's own recursion or any tree.
  const std::string path = temp_file(nested(200000));
  const Issue f = refusal_of([&] { Document::load(path); });
  EXPECT_EQ(f.file, path);
  EXPECT_EQ(f.expected, "nesting at most 32 levels deep");
  std::remove(path.c_str());
  // Block style counts the same way.
  std::string block = "a:\n";
  for (std::size_t d = 1; d <= hil::config::kMaxDepth; ++d) block += std::string(2 * d, ' ') + "b:\n";
  EXPECT_EQ(refusal_of([&] { Document::parse(block, "block.yaml"); }).expected, "nesting at most 32 levels deep");
}

TEST(configLimits, SequenceOrMappingLongerThanTheLimitIsRefused) {
  const std::size_t n = hil::config::kMaxEntries;
  std::string ok = "x: [0";
  for (std::size_t i = 1; i < n; ++i) ok += ",0";
  EXPECT_NO_THROW(Document::parse(ok + "]\n", "ok.yaml"));
  // A generated file half as long again (block style, 900 kB): refused at entry n + 1.
  std::string text = "plant:\n  list:\n";
  for (std::size_t i = 0; i < n + n / 2; ++i) text += "  - 0\n";
  const std::string path = temp_file(text);
  const Issue i = refusal_of([&] { Document::load(path); });
  EXPECT_EQ(i.file, path);
  EXPECT_EQ(i.key, "plant.list");
  EXPECT_EQ(i.expected, "a sequence of at most 100000 entries");
  EXPECT_EQ(i.found, "more at line " + std::to_string(n + 3) + ", column 5");
  std::remove(path.c_str());
  std::string map = "m:\n";
  for (std::size_t k = 0; k <= n; ++k) map += " " + std::to_string(k) + ": 0\n";
  const Issue m = refusal_of([&] { Document::parse(map, "map.yaml"); });
  EXPECT_EQ(m.key, "m");
  EXPECT_EQ(m.expected, "a mapping of at most 100000 entries");
}

// ------------------------------------------------------------ one error style

TEST(configIssues, AStructBuiltInCodeIsRefusedInOneLineNamingKeyAndNumbers) {
  const Issue code{"", "controller.cluster.gimbals", "4 gimbal axes", "3"};
  EXPECT_EQ(code.str(), "expected 4 gimbal axes, got 3 (controller.cluster.gimbals)");
  const Issue file{"s.yaml", "controller.kp", "number", "'fast'"};
  EXPECT_EQ(file.str(), "s.yaml: controller.kp: expected number, found 'fast'");
  try {
    hil::config::refuse("GcmgController", {code});
    FAIL() << "refuse() accepted an issue";
  } catch (const std::invalid_argument& e) {  // a constructor's refusal is an invalid argument
    EXPECT_STREQ(e.what(), "GcmgController: expected 4 gimbal axes, got 3 (controller.cluster.gimbals)");
  }
  try {
    hil::config::refuse("GcmgPlant", {code, Issue{"", "plant.substeps", "integer in [1, 100000]", "0"}});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.issues().size(), 2u);
    EXPECT_STREQ(e.what(),
                 "GcmgPlant: 2 problems: expected 4 gimbal axes, got 3 (controller.cluster.gimbals); "
                 "expected integer in [1, 100000], got 0 (plant.substeps)");
  }
  EXPECT_NO_THROW(hil::config::refuse("GcmgPlant", {}));
}

TEST(configIssues, OpenRangesAndTheirWords) {
  auto d = Document::parse("a: 0\nb: 1e-9\nc: 86400\n", "f");
  const Range positive{0.0, 86400.0, true};
  d.root().number("a", positive, "s");
  EXPECT_DOUBLE_EQ(d.root().number("b", positive, "s"), 1e-9);
  EXPECT_DOUBLE_EQ(d.root().number("c", positive, "s"), 86400.0);
  EXPECT_EQ(only(d), "f: a: expected number in (0, 86400] s, found 0");
  EXPECT_EQ((Range{0.0, std::numeric_limits<double>::infinity(), true}).str(), "> 0");
  EXPECT_EQ((Range{1.0, 2.0, false, true}).str(), "[1, 2)");
  EXPECT_EQ(Range{}.str(), "");
}

TEST(configIssues, AnIssueRecordedTwiceIsListedOnce) {
  // Two loaders reading one shared key (the plant and the controller both read the cluster).
  auto d = Document::parse("cluster: {count: 2}\n", "f");
  for (int k = 0; k < 2; ++k) d.root().child("cluster").integer("count", 4, {3, 16});
  EXPECT_EQ(only(d), "f: cluster.count: expected integer in [3, 16], found 2");
}

TEST(configIssues, AThousandProblemsAreCountedAfterTheFirstFifty) {
  std::string text = "x:\n";
  for (int i = 0; i < 1000; ++i) text += "  - {n: bad}\n";
  auto d = Document::parse(text, "many.yaml");
  for (const auto& e : d.root().list("x", 0, 1000)) e.number("n");
  try {
    d.finish();
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.issues().size(), 1000u);  // every one kept for a program
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("configuration refused (1000 problems):\nmany.yaml: x[0].n: expected number, found 'bad'\n", 0), 0u);
    EXPECT_NE(m.find("\nmany.yaml: x[49].n: "), std::string::npos);
    EXPECT_EQ(m.find("x[50].n"), std::string::npos);
    EXPECT_EQ(m.substr(m.rfind('\n') + 1), "... and 950 more problems");
  }
}
