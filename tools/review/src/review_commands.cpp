#include "hil/tools/review_commands.hpp"

#include "hil/cli/exit_codes.hpp"
#include "hil/review/compare.hpp"
#include "hil/review/plot.hpp"
#include "hil/review/report.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <set>

namespace hil::tools {

namespace {

using namespace hil::review;

std::optional<RunTable> open_run(const char* cmd, const std::string& path) {
  std::string why;
  auto t = load_run(path, &why);
  if (!t) {
    std::fprintf(stderr, "hil %s: %s\n", cmd, why.c_str());
    return std::nullopt;
  }
  if (!t->note.empty()) std::fprintf(stderr, "hil %s: %s: %s; read up to there\n", cmd, path.c_str(), t->note.c_str());
  return t;
}

// ---- hil compare

struct CompareOptions {
  std::string a, b;
  std::vector<std::string> tol;  ///< SIGNAL=VALUE
  double rel = 0.01;
  std::vector<std::string> signals;
  std::string plots;
  Window window;
};

int compare_runs(const CompareOptions& o) {
  Tolerances tol;
  tol.rel = o.rel;
  std::vector<std::pair<std::string, double>> given;
  for (const auto& t : o.tol) {
    const auto eq = t.find('=');
    char* end = nullptr;
    const double v = eq == std::string::npos ? NAN : std::strtod(t.c_str() + eq + 1, &end);
    if (eq == std::string::npos || eq == 0 || !end || *end != '\0' || end == t.c_str() + eq + 1 || !std::isfinite(v) ||
        v < 0) {
      std::fprintf(stderr, "hil compare: --tol: expected SIGNAL=VALUE with VALUE >= 0 in the signal's unit (roll_deg=0.5), found '%s'\n",
                   t.c_str());
      return cli::kUsage;
    }
    tol.abs[t.substr(0, eq)] = v;
    given.emplace_back(t.substr(0, eq), v);
  }
  const auto a = open_run("compare", o.a);
  if (!a) return cli::kUsage;
  const auto b = open_run("compare", o.b);
  if (!b) return cli::kUsage;
  for (const auto& [name, v] : given)
    if (!a->col(name) || !b->col(name)) {
      std::string known;
      int shown = 0;
      for (const auto& n : a->names)
        if (n != "step" && n != "t_s" && b->col(n) && shown++ < 12) known += (known.empty() ? "" : ", ") + n;
      std::fprintf(stderr, "hil compare: --tol %s: no signal '%s' in both runs (signals: %s, ...)\n", name.c_str(),
                   name.c_str(), known.c_str());
      return cli::kUsage;
    }
  if (o.window.from_s > o.window.to_s) {
    std::fprintf(stderr, "hil compare: --from %g is after --to %g\n", o.window.from_s, o.window.to_s);
    return cli::kUsage;
  }
  const Comparison c = compare(*a, *b, tol, o.signals, o.window);
  std::fputs(format_comparison(c, *a, *b).c_str(), stdout);
  if (!c.problem.empty()) {
    std::fprintf(stderr, "hil compare: cannot compare %s with %s: %s\n", o.a.c_str(), o.b.c_str(), c.problem.c_str());
    return cli::kRunsDisagree;
  }
  std::vector<std::string> differ;
  const SignalDiff* first = nullptr;
  for (const auto& s : c.signals)
    if (!s.ok()) {
      differ.push_back(s.name);
      if (!first || (s.first_out_s >= 0 && (first->first_out_s < 0 || s.first_out_s < first->first_out_s))) first = &s;
    }
  if (!o.plots.empty()) {
    // Overlays of what differs; of the attitude when everything agrees.
    std::vector<std::string> draw = differ;
    if (draw.size() > 12) draw.resize(12);
    if (draw.empty()) draw = {"roll_deg", "pitch_deg", "yaw_deg"};
    PlotOptions po;
    po.out_dir = o.plots;
    po.svg = true;
    std::string why;
    const auto figs = plot_overlay(*a, *b, draw, po, &why);
    if (figs.empty() && !why.empty()) {
      std::fprintf(stderr, "hil compare: --plots: %s\n", why.c_str());
      return cli::kOutputIncomplete;
    }
    std::printf("overlays: %zu figures in %s/\n", figs.size(), o.plots.c_str());
  }
  if (differ.empty()) {
    std::printf("the runs agree within the tolerances\n");
    return cli::kDone;
  }
  char at[160];
  if (first->first_out_s >= 0) std::snprintf(at, sizeof at, "from t = %.6g s (max %.4g at t = %.6g s, tolerance %.4g)",
                                             first->first_out_s, first->max_abs, first->max_at_s, first->tol);
  else std::snprintf(at, sizeof at, "(a number in one run only, %zu samples)", first->nan_mismatch);
  std::fprintf(stderr, "hil compare: the runs disagree: %zu of %zu signals beyond tolerance, first %s %s\n", differ.size(),
               c.signals.size(), first->name.c_str(), at);
  return cli::kRunsDisagree;
}

// ---- hil plot

struct PlotCmdOptions {
  std::string run, out, title;
  bool no_svg = false, no_png = false;
  int width_px = 1100;
};

int plot(const PlotCmdOptions& o) {
  if (o.no_svg && o.no_png) {
    std::fprintf(stderr, "hil plot: --no-png and --no-svg: nothing left to draw\n");
    return cli::kUsage;
  }
  std::string why;
  if (gnuplot_version("gnuplot", &why).empty()) {
    std::fprintf(stderr, "hil plot: %s\n", why.c_str());
    return cli::kOutputIncomplete;
  }
  const auto t = open_run("plot", o.run);
  if (!t) return cli::kUsage;
  PlotOptions po;
  po.out_dir = o.out;
  po.title = o.title;
  po.png = !o.no_png;
  po.svg = !o.no_svg;
  po.width_px = o.width_px;
  const auto figs = plot_run(*t, po, &why);
  if (figs.empty()) {
    std::fprintf(stderr, "hil plot: %s\n", why.c_str());
    return cli::kOutputIncomplete;
  }
  for (const auto& f : figs) {
    std::printf("%s:", f.title.c_str());
    for (const auto& file : f.files) std::printf(" %s", file.c_str());
    std::printf("\n");
  }
  return t->note.empty() ? cli::kDone : cli::kOutputIncomplete;
}

// ---- hil report

struct ReportOptions {
  std::string run, out;
};

int report(const ReportOptions& o) {
  const auto t = open_run("report", o.run);
  if (!t) return cli::kUsage;
  std::string why;
  if (!write_report(*t, o.out, &why)) {
    std::fprintf(stderr, "hil report: %s\n", why.c_str());
    return cli::kOutputIncomplete;
  }
  std::printf("report: %s\n", o.out.c_str());
  return t->note.empty() ? cli::kDone : cli::kOutputIncomplete;
}

}  // namespace

void add_review_commands(cli::Program& hil) {
  {
    auto o = std::make_shared<CompareOptions>();
    auto& cmd = hil.command("compare",
                            "compare two runs (run folders or recordings) aligned by sim time: RMS and max difference per "
                            "signal, first time out of tolerance",
                            [o] { return compare_runs(*o); });
    cmd.add_option("a", o->a, "run A: a run folder of hil run, a timeseries.csv or a recording")->required()->type_name("A");
    cmd.add_option("b", o->b, "run B, compared with A at A's sim times")->required()->type_name("B");
    cmd.add_option("--tol", o->tol, "tolerance of one signal in its unit, e.g. roll_deg=0.5 (repeatable)")
        ->type_name("SIGNAL=VALUE");
    cmd.add_option("--rel", o->rel, "default tolerance: this fraction of the signal's peak in A (default 0.01), at least its unit's floor")
        ->check(CLI::Range(0.0, 1.0))
        ->type_name("F");
    cmd.add_option("--signals", o->signals, "compare only these signals (globs: 'omega_*,roll_deg')")
        ->delimiter(',')
        ->type_name("LIST");
    cmd.add_option("--from", o->window.from_s, "compare from this sim time on, s")->check(cli::finite_number())->type_name("T");
    cmd.add_option("--to", o->window.to_s, "compare up to this sim time, s")->check(cli::finite_number())->type_name("T");
    cmd.add_option("--plots", o->plots, "draw overlays (A, B, A - B) of the signals that differ into DIR")->type_name("DIR");
    cmd.footer(
        "Default tolerances: 1% of the signal's peak in A, at least 0.01 deg, 0.01 deg/s, 1e-4 N m s, 1e-5 N m, 1e-4 "
        "(quaternions, manipulability); flags and counters (safe, fault_bits, commands_accepted, rejected_*) must be "
        "equal. Exit 0 when every signal agrees, 5 when one does not.\n\n" +
        cli::exit_code_table());
  }
  {
    auto o = std::make_shared<PlotCmdOptions>();
    auto& cmd = hil.command("plot", "draw a run's figures (PNG and SVG, gnuplot) laid out like P1 Fig. 5, 7 and 8",
                            [o] { return plot(*o); });
    cmd.add_option("run", o->run, "a run folder of hil run, a timeseries.csv or a recording")->required()->type_name("RUN");
    cmd.add_option("-o,--out", o->out, "the folder for the figures")->required()->type_name("DIR");
    cmd.add_option("--title", o->title, "above every figure (default: the run)")->type_name("TEXT");
    cmd.add_flag("--no-svg", o->no_svg, "PNG only");
    cmd.add_flag("--no-png", o->no_png, "SVG only");
    cmd.add_option("--width", o->width_px, "figure width in pixels (default 1100; heights follow the panels)")
        ->check(CLI::Range(300, 4000))
        ->type_name("PX");
    cmd.footer("Figures: results (P1 Fig. 5/7: attitude in x, in y and z, body rates, CMG momentum, gimbal angles and "
               "rates, control torque, manipulability of R and A), stepper (P1 Fig. 8: theta_z and its rate), wheels "
               "(P1 Fig. 6, a VSCMG recording), command_error (P2, when the run has one); each with its gnuplot script "
               "NAME.gp beside it.\n\n" +
               cli::exit_code_table());
  }
  {
    auto o = std::make_shared<ReportOptions>();
    auto& cmd = hil.command("report", "write one self-contained HTML page of a run: result, health, figures, versions",
                            [o] { return report(*o); });
    cmd.add_option("run", o->run, "a run folder of hil run (or a recording)")->required()->type_name("RUN");
    cmd.add_option("-o,--out", o->out, "the page to write, e.g. report.html")->required()->type_name("FILE");
  }
}

}  // namespace hil::tools
