// Named figures of a run, and the paper check: a scenario may carry the paper's
// expected figures with tolerances (`expect:` section); `hil run` prints figure,
// paper value, this run and the verdict, and fails when a figure misses.
#pragma once

#include "hil/config/params.hpp"
#include "hil/runner/record.hpp"

#include <optional>
#include <string>
#include <vector>

namespace hil::runner {

/// Part of a run a figure is drawn from: the rows with from_s <= t_s <= to_s, with
/// 1e-9 s of slack on both sides for times computed as k * dt. Either side may be
/// open (the start or the end of the run).
struct Window {
  std::optional<double> from_s, to_s;
  bool whole_run() const { return !from_s && !to_s; }
  bool contains(double t_s) const;
  /// "[0, 0.1] s", "[2, end] s"; empty for the whole run.
  std::string label() const;
};

/// One expected figure of the scenario's `expect.figures` list.
struct Expectation {
  std::string figure;  ///< a name from figure_names()
  double paper = 0;    ///< the paper's value, in the figure's unit
  double tol = 0;      ///< accepted |this run - paper|
  std::string note;    ///< where the paper says it ("P1 Fig. 7c")
  Window window;       ///< optional `from_s` / `to_s` keys; whole run by default
};

struct PaperCheck {
  std::string source;                 ///< `expect.source`, e.g. "P1 section 5, Figures 7-8"
  std::vector<Expectation> figures;
};

/// Every figure name a scenario may expect, with its unit ("deg/s", "s", "-").
std::vector<std::pair<std::string, std::string>> figure_names();

/// Value of a named figure for the rows of `r` inside `w` against `target_q`; nullopt
/// if the run has no such figure (e.g. gimbal 5 of a 4-CMG cluster, no controller
/// status, no row inside the window).
std::optional<double> figure(const Record& r, const Eigen::Vector4d& target_q, double dt_s,
                             const std::string& name, const Window& w = {});

/// The `expect` keys, declared once.
void visit(config::Visitor& v, PaperCheck& pc);
/// Every problem of `pc`: declared ranges, unknown figure names (with the list of known
/// ones), a window with from_s > to_s (with both numbers).
std::vector<config::Issue> check(const PaperCheck& pc);
/// Reads the optional `expect` section; problems are recorded on the document.
PaperCheck loadPaperCheck(const hil::config::Node& root);

struct CheckRow {
  Expectation e;
  std::optional<double> value;
  bool ok = false;
};

std::vector<CheckRow> check(const PaperCheck& pc, const Record& r, const Eigen::Vector4d& target_q, double dt_s);
std::string format_check(const PaperCheck& pc, const std::vector<CheckRow>& rows);

}  // namespace hil::runner
