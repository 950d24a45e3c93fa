#include "hil/review/plot.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

namespace hil::review {

namespace fs = std::filesystem;

namespace {

struct Line {
  std::string column;  ///< in the table
  std::string label;
  bool dashed = false;
  int color = 0;  ///< gnuplot line colour index, 0: the next one
};

struct Panel {
  std::string title, ylabel;
  std::vector<Line> lines;
};

struct Layout {
  std::string name, title;
  int rows = 1, cols = 1;
  std::vector<Panel> panels;
  int panel_height_px = 300;
};

/// gnuplot's single-quoted string: a quote is doubled.
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

/// Gnuplot's enhanced text would read _ as a subscript: names are printed as they are.
std::string plain(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '_' || c == '^' || c == '{' || c == '}' || c == '@' || c == '&' || c == '~') out += '\\';
    out += c;
  }
  return out;
}

std::string num(double v) {
  if (std::isnan(v)) return "NaN";
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

/// A datablock: t_s and the given columns of each table, one row per table row.
std::string datablock(const std::string& name, const RunTable& t, const std::vector<std::string>& columns) {
  std::string s = "$" + name + " << EOD\n";
  const auto* time = t.col("t_s");
  std::vector<const std::vector<double>*> cs;
  for (const auto& c : columns) cs.push_back(t.col(c));
  for (std::size_t r = 0; r < t.rows(); ++r) {
    s += num((*time)[r]);
    for (const auto* c : cs) s += " " + (c ? num((*c)[r]) : std::string("NaN"));
    s += "\n";
  }
  return s + "EOD\n";
}

std::string run_gnuplot(const std::string& gnuplot, const std::string& script) {
  const std::string cmd = gnuplot + " " + quoted(script) + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> p(::popen(cmd.c_str(), "r"), ::pclose);
  if (!p) return "cannot run " + gnuplot;
  std::string out;
  char buf[1024];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p.get())) > 0) out.append(buf, n);
  const int st = ::pclose(p.release());
  if (st != 0 || out.find("rror") != std::string::npos) {
    std::string first = out.substr(0, out.find('\n'));
    if (WIFEXITED(st) && WEXITSTATUS(st) == 127) return gnuplot + ": not found (Debian: apt-get install gnuplot-nox)";
    // gnuplot reports the line in error on the lines before "line N:".
    const auto at = out.find("line ");
    if (at != std::string::npos) first = out.substr(at, out.find('\n', at) - at);
    return gnuplot + " failed on " + script + ": " + (first.empty() ? "exit status " + std::to_string(st) : first);
  }
  return "";
}

/// Writes NAME.gp (data inline) and runs it: NAME.png and NAME.svg.
bool draw(const Layout& l, const std::string& data, const std::vector<std::vector<int>>& columns,
          const PlotOptions& o, Figure* f, std::string* why) {
  const int height = l.rows * l.panel_height_px + 60;
  std::string body = "set multiplot layout " + std::to_string(l.rows) + "," + std::to_string(l.cols) + " title " +
                     quoted(plain(l.title)) + " font ',13'\n";
  for (std::size_t p = 0; p < l.panels.size(); ++p) {
    const Panel& panel = l.panels[p];
    body += "set title " + quoted(plain(panel.title)) + "\nset ylabel " + quoted(plain(panel.ylabel)) + "\n";
    std::string plot = "plot ";
    for (std::size_t i = 0; i < panel.lines.size(); ++i) {
      const Line& line = panel.lines[i];
      plot += std::string(i ? ", " : "") + "$d using 1:" + std::to_string(columns[p][i]) + " with lines lw 1.5" +
              (line.dashed ? " dt 2" : "") + (line.color ? " lc " + std::to_string(line.color) : "") + " title " + quoted(plain(line.label));
    }
    body += plot + "\n";
  }
  body += "unset multiplot\n";
  const std::string gp = (fs::path(o.out_dir) / (l.name + ".gp")).string();
  std::ofstream s(gp);
  s << "# " << l.title << "\n# drawn by hil plot; redraw with: gnuplot " << l.name << ".gp\n"
    << data
    << "set grid\nset key top right font ',9' samplen 2\nset xlabel 'sim time t, s'\nset datafile missing 'NaN'\n"
    << "set tics font ',9'\nset lmargin 11\n";
  if (o.png)
    s << "set terminal pngcairo size " << o.width_px << "," << height << " font 'DejaVu Sans,10'\nset output "
      << quoted(l.name + ".png") << "\n" << body << "set output\n";
  if (o.svg)
    s << "set terminal svg size " << o.width_px << "," << height << " dynamic font 'DejaVu Sans,10'\nset output "
      << quoted(l.name + ".svg") << "\n" << body << "set output\n";
  s.close();
  if (!s) {
    *why = gp + ": cannot write";
    return false;
  }
  // Relative outputs: gnuplot runs in the figure's folder.
  const std::string err = run_gnuplot("cd " + quoted(o.out_dir) + " && " + o.gnuplot, l.name + ".gp");
  if (!err.empty()) {
    *why = err;
    return false;
  }
  f->name = l.name;
  f->title = l.title;
  if (o.png) f->files.push_back((fs::path(o.out_dir) / (l.name + ".png")).string());
  if (o.svg) f->files.push_back((fs::path(o.out_dir) / (l.name + ".svg")).string());
  f->files.push_back(gp);
  return true;
}

/// Draws `l` from table `t`: lines whose column the table lacks (or has no number in) are left out.
bool draw_table(Layout l, const RunTable& t, const PlotOptions& o, std::vector<Figure>* out, std::string* why) {
  std::vector<std::string> cols;
  std::vector<std::vector<int>> index;
  for (auto& p : l.panels) {
    p.lines.erase(std::remove_if(p.lines.begin(), p.lines.end(), [&t](const Line& x) { return !t.has(x.column); }),
                  p.lines.end());
    index.emplace_back();
    for (const auto& line : p.lines) {
      auto it = std::find(cols.begin(), cols.end(), line.column);
      if (it == cols.end()) {
        cols.push_back(line.column);
        it = cols.end() - 1;
      }
      index.back().push_back(static_cast<int>(it - cols.begin()) + 2);
    }
  }
  // A panel without a line would be an empty frame: say there is nothing.
  for (auto& p : l.panels)
    if (p.lines.empty()) p.title += " (not in this run)";
  for (std::size_t p = 0; p < l.panels.size(); ++p)
    if (l.panels[p].lines.empty()) {
      l.panels[p].lines.push_back({"t_s", "-", false});
      index[p].push_back(1);
    }
  Figure f;
  if (!draw(l, datablock("d", t, cols), index, o, &f, why)) return false;
  out->push_back(f);
  return true;
}

std::vector<Line> xyz(const std::string& head, const std::string& tail, const std::string& label, bool dashed = false) {
  std::vector<Line> v;
  int color = 1;
  for (const char* a : {"x", "y", "z"}) v.push_back({head + a + tail, label + a, dashed, color++});
  return v;
}

bool varies(const RunTable& t, const std::string& column) {
  const auto* c = t.col(column);
  if (!c) return false;
  double lo = INFINITY, hi = -INFINITY;
  for (double v : *c)
    if (!std::isnan(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  return hi > lo;
}

}  // namespace

std::string gnuplot_version(const std::string& gnuplot, std::string* why) {
  std::unique_ptr<FILE, int (*)(FILE*)> p(::popen((gnuplot + " --version 2>&1").c_str(), "r"), ::pclose);
  std::string out;
  char buf[256];
  std::size_t n;
  while (p && (n = std::fread(buf, 1, sizeof buf, p.get())) > 0) out.append(buf, n);
  const int st = p ? ::pclose(p.release()) : -1;
  if (st != 0 || out.rfind("gnuplot", 0) != 0) {
    *why = gnuplot + ": not found or not gnuplot (Debian: apt-get install gnuplot-nox)";
    return "";
  }
  return out.substr(0, out.find('\n'));
}

std::vector<Figure> plot_run(const RunTable& t, const PlotOptions& o, std::string* why) {
  std::vector<Figure> out;
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) {
    *why = o.out_dir + ": cannot create: " + ec.message();
    return {};
  }
  if (t.rows() == 0) {
    *why = t.source + ": no rows to plot";
    return {};
  }
  const std::string title = o.title.empty() ? t.source : o.title;
  const int n = t.gimbals();
  std::vector<Line> angles, rates;
  for (int i = 1; i <= n; ++i) {
    angles.push_back({"gimbal_" + std::to_string(i) + "_deg", "delta_" + std::to_string(i)});
    rates.push_back({"gimbal_rate_" + std::to_string(i) + "_deg_s", "delta_dot_" + std::to_string(i)});
  }
  auto torque = xyz("torque_cmd_", "_Nm", "T_c ");
  for (auto& l : xyz("torque_produced_", "_Nm", "J u ", true)) torque.push_back(l);
  Layout results{"results", title + ": attitude, rates, momentum, gimbals, torque, manipulability (P1 Fig. 5, 7)", 4, 2,
                 {{"(a) attitude angle in x", "roll, deg", {{"roll_deg", "roll"}}},
                  {"(b) attitude angle in y, z", "deg", {{"pitch_deg", "pitch"}, {"yaw_deg", "yaw"}}},
                  {"(c) angular velocity", "omega_B, deg/s", xyz("omega_", "_deg_s", "omega_")},
                  {"(d) CMG momentum", "h_B, N m s", xyz("h_", "_Nms", "h_")},
                  {"(e) gimbal angles", "delta, deg", angles},
                  {"(f) gimbal rates", "delta dot, deg/s", rates},
                  {"(g) control torque on the body (T_c; J u dashed)", "N m", torque},
                  {"(h) manipulability index", "sqrt(det(J J^T))", {{"manipulability", "R (GCMG)"}, {"manipulability_A", "A (CMG only)"}}}},
                 280};
  if (!draw_table(results, t, o, &out, why)) return {};
  Layout stepper{"stepper", title + ": cluster stepper (P1 Fig. 8)", 1, 2,
                 {{"(a) angle theta_z", "deg", {{"theta_z_deg", "theta_z"}}},
                  {"(b) rate theta_z dot", "deg/s", {{"theta_z_rate_deg_s", "theta_z dot"}}}},
                 320};
  if (!draw_table(stepper, t, o, &out, why)) return {};
  std::vector<Line> wheels;
  for (int i = 1; t.col("wheel_speed_" + std::to_string(i) + "_rad_s"); ++i)
    wheels.push_back({"wheel_speed_" + std::to_string(i) + "_rad_s", "Omega_" + std::to_string(i)});
  bool wheels_vary = false;
  for (const auto& w : wheels) wheels_vary = wheels_vary || varies(t, w.column);
  if (wheels_vary) {
    Layout l{"wheels", title + ": flywheel speeds (P1 Fig. 6, VSCMG)", 1, 1, {{"flywheel speeds", "Omega, rad/s", wheels}}, 360};
    if (!draw_table(l, t, o, &out, why)) return {};
  }
  if (varies(t, "command_error_Nm")) {
    Layout l{"command_error", title + ": steering command error (P2 eq. 74-80)", 1, 1,
             {{"|request - J u|", "N m", {{"command_error_Nm", "this law"}, {"reference_error_Nm", "reference law", true}}}},
             360};
    if (!draw_table(l, t, o, &out, why)) return {};
  }
  return out;
}

std::vector<Figure> plot_overlay(const RunTable& a, const RunTable& b, const std::vector<std::string>& signals,
                                 const PlotOptions& o, std::string* why) {
  std::vector<Figure> out;
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) {
    *why = o.out_dir + ": cannot create: " + ec.message();
    return {};
  }
  for (const auto& s : signals) {
    if (!a.col(s) || !b.col(s)) continue;
    // B at A's sim times (interpolated between its neighbours when they differ, as
    // hil compare does); nothing outside B's span.
    RunTable d;
    d.source = a.source;
    d.names = {"t_s", "a", "b", "diff"};
    d.cols.assign(4, {});
    const auto& ta = *a.col("t_s");
    const auto& tb = *b.col("t_s");
    const auto& xa = *a.col(s);
    const auto& xb = *b.col(s);
    std::size_t j = 0;
    for (std::size_t i = 0; i < ta.size(); ++i) {
      while (j + 1 < tb.size() && tb[j + 1] <= ta[i] + 1e-9) ++j;
      double vb = NAN;
      if (!tb.empty() && std::abs(tb[j] - ta[i]) <= 1e-9) vb = xb[j];
      else if (j + 1 < tb.size() && tb[j] < ta[i] && ta[i] < tb[j + 1])
        vb = xb[j] + (ta[i] - tb[j]) / (tb[j + 1] - tb[j]) * (xb[j + 1] - xb[j]);
      d.cols[0].push_back(ta[i]);
      d.cols[1].push_back(xa[i]);
      d.cols[2].push_back(vb);
      d.cols[3].push_back(xa[i] - vb);
    }
    Layout l{"compare_" + s, (o.title.empty() ? s : o.title + ": " + s), 2, 1,
             {{s + ": A solid, B dashed", s, {{"a", "A " + a.source}, {"b", "B " + b.source, true}}},
              {"difference A - B", s, {{"diff", "A - B"}}}},
             300};
    if (!draw_table(l, d, o, &out, why)) return {};
  }
  return out;
}

}  // namespace hil::review
