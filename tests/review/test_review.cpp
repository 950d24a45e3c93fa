// hil::review on in-process runs of the shipped P1 scenario (no DDS): a run folder reads
// back as written; a run compared with itself gives zero, a perturbed one names the
// signal and the time it left its tolerance, a run at another step is interpolated; the
// figures are PNG and SVG files gnuplot drew; the report embeds them; the commands exit
// 0, 5 (disagree) and 64 (bad input) with one line.
#include "hil/review/compare.hpp"
#include "hil/review/plot.hpp"
#include "hil/review/report.hpp"
#include "hil/review/run_table.hpp"

#include "hil/cli/exit_codes.hpp"
#include "hil/runner/in_process.hpp"
#include "hil/runner/process.hpp"
#include "hil/runner/record.hpp"
#include "hil/runner/scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hil::review {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "hil-review-XXXXXX").string();
    path = ::mkdtemp(t.data());
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string operator/(const std::string& n) const { return (path / n).string(); }
};

std::string read(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

const runner::Record& p1_run() {
  static const runner::Record r =
      runner::run_in_process(runner::loadScenario(std::string(HIL_SOURCE_DIR) + "/scenarios/gcmg_roll90.yaml"));
  return r;
}

/// A run folder holding `r` as timeseries.csv.
std::string folder(const TempDir& d, const std::string& name, const runner::Record& r) {
  fs::create_directories(d / name);
  std::ofstream f(d / (name + "/timeseries.csv"));
  runner::write_csv(f, r);
  return d / name;
}

RunTable load(const std::string& p) {
  std::string why;
  auto t = load_run(p, &why);
  EXPECT_TRUE(t) << why;
  return t ? *t : RunTable{};
}

TEST(RunTable, ARunFolderReadsBackAsWritten) {
  TempDir d;
  const auto& r = p1_run();
  const RunTable t = load(folder(d, "a", r));
  EXPECT_EQ(t.kind, "run folder");
  ASSERT_EQ(t.rows(), r.rows.size());
  EXPECT_EQ(t.gimbals(), 4);
  EXPECT_EQ(t.note, "");
  const auto& omega = *t.col("omega_x_deg_s");
  for (std::size_t i = 0; i < r.rows.size(); i += 101) {
    EXPECT_EQ((*t.col("t_s"))[i], r.rows[i].state.t_s);
    EXPECT_EQ(omega[i], r.rows[i].state.omega_B[0] * (180.0 / 3.14159265358979323846));
  }
  // The final step has no gateway answer: an empty cell, NaN.
  EXPECT_TRUE(std::isnan(t.col("safe")->back()));
  EXPECT_FALSE(t.has("nope"));
}

TEST(RunTable, ATruncatedCsvIsReadUpToItsLastWholeLine) {
  TempDir d;
  const std::string dir = folder(d, "a", p1_run());
  std::string text = read(dir + "/timeseries.csv");
  text.resize(text.size() - 40);  // the last line cut short, as by a kill mid-write
  std::ofstream(dir + "/timeseries.csv", std::ios::trunc) << text;
  const RunTable t = load(dir);
  EXPECT_EQ(t.rows(), p1_run().rows.size() - 1);
  EXPECT_NE(t.note.find("line " + std::to_string(p1_run().rows.size() + 1)), std::string::npos) << t.note;
}

TEST(RunTable, WhatIsNoRunIsNamed) {
  TempDir d;
  std::string why;
  EXPECT_FALSE(load_run(d / "missing", &why));
  EXPECT_NE(why.find("missing: no such file"), std::string::npos) << why;
  fs::create_directories(d / "empty");
  EXPECT_FALSE(load_run(d / "empty", &why));
  EXPECT_NE(why.find("no timeseries.csv"), std::string::npos) << why;
  std::ofstream(d / "x.csv") << "a,b\n1,2\n";
  EXPECT_FALSE(load_run(d / "x.csv", &why));
  EXPECT_NE(why.find("expected a timeseries.csv"), std::string::npos) << why;
}

TEST(Compare, ARunComparedWithItselfGivesZero) {
  TempDir d;
  const RunTable a = load(folder(d, "a", p1_run())), b = load(folder(d, "b", p1_run()));
  const Comparison c = compare(a, b, Tolerances{});
  EXPECT_TRUE(c.agree()) << format_comparison(c, a, b);
  EXPECT_EQ(c.aligned, p1_run().rows.size());
  EXPECT_FALSE(c.interpolated);
  EXPECT_GT(c.signals.size(), 40u);
  for (const auto& s : c.signals) {
    EXPECT_EQ(s.rms, 0.0) << s.name;
    EXPECT_EQ(s.max_abs, 0.0) << s.name;
    EXPECT_EQ(s.first_out_s, -1.0) << s.name;
  }
}

TEST(Compare, APerturbedRunNamesTheSignalAndWhenItLeftItsTolerance) {
  TempDir d;
  runner::Record r = p1_run();
  // The body rate about y off by 0.05 deg/s from t = 10 s on (step 1000).
  for (std::size_t k = 1000; k < r.rows.size(); ++k) r.rows[k].state.omega_B[1] += 0.05 * M_PI / 180.0;
  const RunTable a = load(folder(d, "a", p1_run())), b = load(folder(d, "b", r));
  const Comparison c = compare(a, b, Tolerances{});
  EXPECT_FALSE(c.agree());
  std::vector<std::string> differ;
  for (const auto& s : c.signals)
    if (!s.ok()) {
      differ.push_back(s.name);
      EXPECT_NEAR(s.first_out_s, 10.0, 1e-9);
      EXPECT_NEAR(s.max_abs, 0.05, 1e-9);
      EXPECT_NEAR(s.rms, 0.05 * std::sqrt(1001.0 / 2001.0), 1e-9);
      EXPECT_GE(s.max_at_s, 10.0);
    }
  EXPECT_EQ(differ, std::vector<std::string>{"omega_y_deg_s"});
  EXPECT_NE(format_comparison(c, a, b).find("omega_y_deg_s"), std::string::npos);
  // A wider tolerance of that signal: they agree.
  Tolerances wide;
  wide.abs["omega_y_deg_s"] = 0.06;
  EXPECT_TRUE(compare(a, b, wide).agree());
  // Up to t = 9.99 s, before the perturbation: they agree; from 10 s on: not.
  Window before;
  before.to_s = 9.995;
  const Comparison early = compare(a, b, Tolerances{}, {}, before);
  EXPECT_TRUE(early.agree());
  EXPECT_EQ(early.aligned, 1000u);
  Window after;
  after.from_s = 10.0;
  EXPECT_FALSE(compare(a, b, Tolerances{}, {}, after).agree());
  // Only the attitude compared: they agree too.
  EXPECT_TRUE(compare(a, b, Tolerances{}, {"roll_deg", "pitch_deg", "yaw_deg"}).agree());
}

TEST(Compare, FlagsAndCountersMustBeEqual) {
  EXPECT_EQ(default_floor("safe"), 0.0);
  EXPECT_EQ(default_floor("rejected_stale"), 0.0);
  EXPECT_EQ(default_floor("gimbal_rate_saturated"), 0.0);
  EXPECT_EQ(default_floor("roll_deg"), 0.01);
  EXPECT_EQ(default_floor("omega_x_deg_s"), 0.01);
  Tolerances t;
  EXPECT_EQ(t.of("roll_deg", 90.0), 0.9);  // 1 % of the peak
  EXPECT_EQ(t.of("roll_deg", 0.1), 0.01);  // the floor
  EXPECT_EQ(t.of("commands_accepted", 2000.0), 0.0);
}

TEST(Compare, ARunAtAnotherStepIsInterpolatedAtTheFirstRunsTimes) {
  TempDir d;
  const RunTable a = load(folder(d, "a", p1_run()));
  // B: every other row (dt 0.02 s), so half of A's times fall between B's samples.
  runner::Record half;
  for (std::size_t k = 0; k < p1_run().rows.size(); k += 2) half.rows.push_back(p1_run().rows[k]);
  const RunTable b = load(folder(d, "b", half));
  const Comparison c = compare(a, b, Tolerances{}, {"t_s", "roll_deg", "theta_z_deg"});
  EXPECT_TRUE(c.interpolated);
  EXPECT_EQ(c.aligned, p1_run().rows.size());
  ASSERT_EQ(c.signals.size(), 2u);
  for (const auto& s : c.signals) {
    EXPECT_GT(s.max_abs, 0.0) << s.name << ": the interpolation error of a smooth signal, not zero";
    EXPECT_TRUE(s.ok()) << s.name << " max " << s.max_abs << " tol " << s.tol;
  }
}

TEST(Compare, RunsWithoutCommonTimeCannotBeCompared) {
  TempDir d;
  runner::Record early, late;
  for (std::size_t k = 0; k < 100; ++k) early.rows.push_back(p1_run().rows[k]);
  for (std::size_t k = 1000; k < 1100; ++k) late.rows.push_back(p1_run().rows[k]);
  const RunTable a = load(folder(d, "a", early)), b = load(folder(d, "b", late));
  const Comparison c = compare(a, b, Tolerances{});
  EXPECT_FALSE(c.agree());
  EXPECT_NE(c.problem.find("no common sim time"), std::string::npos) << c.problem;
}

bool have_gnuplot() {
  std::string why;
  return !gnuplot_version("gnuplot", &why).empty();
}

TEST(Plot, FiguresAreDrawnAsPngAndSvgWithTheirScripts) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot not installed (apt-get install gnuplot-nox)";
  TempDir d;
  const RunTable t = load(folder(d, "a", p1_run()));
  PlotOptions o;
  o.out_dir = d / "fig";
  std::string why;
  const auto figs = plot_run(t, o, &why);
  ASSERT_FALSE(figs.empty()) << why;
  std::vector<std::string> names;
  for (const auto& f : figs) names.push_back(f.name);
  // P1 Fig. 5/7 and Fig. 8, the command error; no flywheel figure (no speeds in a run folder).
  EXPECT_EQ(names, (std::vector<std::string>{"results", "stepper", "command_error"}));
  for (const char* n : {"results", "stepper"}) {
    const std::string png = read(d / (std::string("fig/") + n + ".png"));
    ASSERT_GT(png.size(), 10000u) << n;
    EXPECT_EQ(png.substr(1, 3), "PNG");
    const std::string svg = read(d / (std::string("fig/") + n + ".svg"));
    EXPECT_NE(svg.find("<svg"), std::string::npos);
    const std::string gp = read(d / (std::string("fig/") + n + ".gp"));
    EXPECT_NE(gp.find("$d << EOD"), std::string::npos);
  }
  const std::string svg = read(d / "fig/results.svg");
  for (const char* label : {"attitude angle in x", "gimbal rates", "manipulability index", "omega_B, deg/s", "h_B, N m s"}) {
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  }
  EXPECT_NE(read(d / "fig/stepper.svg").find("theta_z"), std::string::npos);
}

TEST(Plot, OverlaysOfTwoRuns) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot not installed";
  TempDir d;
  const RunTable a = load(folder(d, "a", p1_run())), b = load(folder(d, "b", p1_run()));
  PlotOptions o;
  o.out_dir = d / "cmp";
  std::string why;
  const auto figs = plot_overlay(a, b, {"roll_deg", "not_a_signal"}, o, &why);
  ASSERT_EQ(figs.size(), 1u) << why;
  EXPECT_EQ(figs[0].name, "compare_roll_deg");
  EXPECT_EQ(read(d / "cmp/compare_roll_deg.png").substr(1, 3), "PNG");
}

TEST(Report, APageWithTheVerdictTheEventsAndTheFiguresEmbedded) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot not installed";
  TempDir d;
  runner::Record r = p1_run();
  // The gateway goes SAFE at step 500 and rejects two commands at step 700.
  for (std::size_t k = 500; k < r.rows.size(); ++k) r.rows[k].act.safe = true;
  for (std::size_t k = 700; k < r.rows.size(); ++k) r.rows[k].act.rejected[2] += 2;
  const std::string dir = folder(d, "a", r);
  std::ofstream(dir + "/summary.json") << R"({"scenario": "gcmg_roll90", "final_attitude_error_deg": 0.5,
    "verdict": {"status": "unhealthy", "complete": true, "reason": "SAFE 15.0 s", "exit_code": 4},
    "health": {"safe_episodes": [{"from_s": 5.0, "to_s": null, "reason": "emergency stop"}], "lost_samples": 0,
               "timing": [{"process": "plant", "overruns": 0, "missed_deadlines": 0, "set_aside": 0, "refused": 0}]}})";
  std::ofstream(dir + "/paper_check.txt") << "Paper check (P1):\n  min_manipulability_R  0.466  0.4658  +-0.005  ok  Fig. 7h\n";
  const RunTable t = load(dir);
  const auto ev = events(t);
  ASSERT_GE(ev.size(), 2u);
  EXPECT_NEAR(ev[0].t_s, 5.0, 1e-9);
  EXPECT_EQ(ev[0].what, "SAFE entered");
  EXPECT_NEAR(ev[1].t_s, 7.0, 1e-9);
  EXPECT_EQ(ev[1].what, "rejected over_limit +2");
  std::string why;
  ASSERT_TRUE(write_report(t, d / "report.html", &why)) << why;
  const std::string page = read(d / "report.html");
  EXPECT_NE(page.find("Verdict: unhealthy"), std::string::npos);
  EXPECT_NE(page.find("SAFE 15.0 s"), std::string::npos);
  EXPECT_NE(page.find("emergency stop"), std::string::npos);
  EXPECT_NE(page.find("final_attitude_error_deg"), std::string::npos);
  EXPECT_NE(page.find("min_manipulability_R  0.466  0.4658"), std::string::npos) << "the paper check";
  EXPECT_NE(page.find("rejected over_limit +2"), std::string::npos);
  EXPECT_EQ(std::count(page.begin(), page.end(), '\n') > 10, true);
  std::size_t images = 0;
  for (auto at = page.find("data:image/png;base64,iVBORw0KGgo"); at != std::string::npos;
       at = page.find("data:image/png;base64,iVBORw0KGgo", at + 1))
    ++images;
  EXPECT_EQ(images, 3u) << "every figure, embedded";
  EXPECT_EQ(page.find("src=\"http"), std::string::npos) << "self-contained";
}

TEST(Report, Base64) {
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64(std::string("\xff\x00\x80", 3)), "/wCA");
}

// ---- the command lines

struct Out {
  int code;
  std::string out, err;
};

Out hil(const TempDir& d, const std::vector<std::string>& args) {
  std::vector<std::string> argv = {std::string(HIL_BIN_DIR) + "/hil"};
  argv.insert(argv.end(), args.begin(), args.end());
  auto c = runner::spawn(argv, "hil", d / "o.txt", d / "e.txt");
  while (!runner::poll(c)) ::usleep(5000);
  return {c.status, read(d / "o.txt"), read(d / "e.txt")};
}

TEST(ReviewCommands, CompareExitsZeroWhenTheRunsAgreeAndFiveWhenNot) {
  TempDir d;
  runner::Record r = p1_run();
  for (std::size_t k = 1500; k < r.rows.size(); ++k) r.rows[k].state.gimbal_angle[2] += 2.0 * M_PI / 180.0;
  const std::string a = folder(d, "a", p1_run()), b = folder(d, "b", p1_run()), c = folder(d, "c", r);
  auto same = hil(d, {"compare", a, b});
  EXPECT_EQ(same.code, 0) << same.err;
  EXPECT_NE(same.out.find("the runs agree within the tolerances"), std::string::npos) << same.out;
  auto differ = hil(d, {"compare", a, c});
  EXPECT_EQ(differ.code, cli::kRunsDisagree) << differ.out << differ.err;
  EXPECT_EQ(std::count(differ.err.begin(), differ.err.end(), '\n'), 1) << differ.err;
  EXPECT_NE(differ.err.find("first gimbal_3_deg from t = 15 s"), std::string::npos) << differ.err;
  auto tol = hil(d, {"compare", a, c, "--tol", "gimbal_3_deg=2.5"});
  EXPECT_EQ(tol.code, 0) << tol.out << tol.err;
  auto before = hil(d, {"compare", a, c, "--to", "14.9"});
  EXPECT_EQ(before.code, 0) << before.out << before.err;
}

TEST(ReviewCommands, BadInputIsRefusedWithOneLine) {
  TempDir d;
  const std::string a = folder(d, "a", p1_run());
  std::ofstream(d / "junk.db") << "not a recording";
  const struct {
    std::vector<std::string> args;
    int code;
    std::string words;
  } cases[] = {
      {{"compare", a}, cli::kUsage, "b"},
      {{"compare", a, d / "nope"}, cli::kUsage, "nope: no such file"},
      {{"compare", a, a, "--tol", "roll_deg"}, cli::kUsage, "expected SIGNAL=VALUE"},
      {{"compare", a, a, "--tol", "roll_deg=-1"}, cli::kUsage, "VALUE >= 0"},
      {{"compare", a, a, "--tol", "rol_deg=1"}, cli::kUsage, "no signal 'rol_deg'"},
      {{"compare", a, a, "--rel", "2"}, cli::kUsage, "--rel"},
      {{"compare", a, a, "--from", "5", "--to", "4"}, cli::kUsage, "--from 5 is after --to 4"},
      {{"compare", a, a, "--to", "x"}, cli::kUsage, "--to"},
      {{"compare", a, d / "junk.db"}, cli::kUsage, "expected a timeseries.csv"},
      {{"plot", a}, cli::kUsage, "--out"},
      {{"plot", d / "nope", "-o", d / "f"}, cli::kUsage, "no such file"},
      {{"plot", a, "-o", d / "f", "--no-png", "--no-svg"}, cli::kUsage, "nothing left to draw"},
      {{"report", a}, cli::kUsage, "--out"},
  };
  for (const auto& c : cases) {
    const auto r = hil(d, c.args);
    std::string what;
    for (const auto& x : c.args) what += x + " ";
    EXPECT_EQ(r.code, c.code) << what << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << what << r.err;
    EXPECT_NE(r.err.find(c.words), std::string::npos) << what << r.err;
  }
  for (const char* cmd : {"compare", "plot", "report"}) {
    const auto r = hil(d, {cmd, "--help"});
    EXPECT_EQ(r.code, 0) << cmd;
    EXPECT_NE(r.out.find("exit codes:"), std::string::npos) << cmd;
  }
}

}  // namespace
}  // namespace hil::review
