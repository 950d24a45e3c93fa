// Figures of a run drawn by gnuplot (pngcairo and svg terminals), laid out like the
// papers': P1 Fig. 5/7 (attitude angle in x, in y and z, body rates, cluster momentum,
// gimbal angles, gimbal rates, torque on the body, manipulability of R and A), P1 Fig. 8
// (theta_z and its rate), P1 Fig. 6 (flywheel speeds, VSCMG recordings) and P2's command
// error when the run has one. Each figure's gnuplot script is kept beside it (NAME.gp,
// data inline), so a figure can be redrawn or restyled without the testbed.
#pragma once

#include "hil/review/run_table.hpp"

#include <string>
#include <vector>

namespace hil::review {

struct PlotOptions {
  std::string out_dir;
  std::string title;          ///< above every figure ("" = the run's source)
  bool png = true, svg = true;
  std::string gnuplot = "gnuplot";
  int width_px = 1100;        ///< PNG width; heights follow the panels
};

struct Figure {
  std::string name;   ///< "results"
  std::string title;  ///< "P1 Fig. 5/7 layout: attitude, rates, momentum, gimbals, torque, manipulability"
  std::vector<std::string> files;  ///< what was written (png, svg, gp)
};

/// Draws the figures of `t` into o.out_dir (created). Empty with *why when gnuplot is
/// missing or fails (its first error line) or a file cannot be written.
std::vector<Figure> plot_run(const RunTable& t, const PlotOptions& o, std::string* why);

/// Overlays of A and B (solid, dashed) with their difference below, one figure per
/// signal group of `signals` (e.g. the ones that disagree), named compare_GROUP.
std::vector<Figure> plot_overlay(const RunTable& a, const RunTable& b, const std::vector<std::string>& signals,
                                 const PlotOptions& o, std::string* why);

/// "gnuplot 5.4 patchlevel 4", or "" with *why when it cannot be run.
std::string gnuplot_version(const std::string& gnuplot, std::string* why);

}  // namespace hil::review
