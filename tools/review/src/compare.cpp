#include "hil/review/compare.hpp"

#include <fnmatch.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

namespace hil::review {

namespace {

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

bool starts_with(const std::string& s, const std::string& head) { return s.rfind(head, 0) == 0; }

}  // namespace

double default_floor(const std::string& n) {
  if (n == "step" || n == "safe" || n == "fault_bits" || n == "commands_accepted" || n == "has_reference" ||
      starts_with(n, "rejected_") || ends_with(n, "_saturated"))
    return 0.0;
  if (ends_with(n, "_deg_s2")) return 0.1;
  if (ends_with(n, "_deg_s")) return 0.01;
  if (ends_with(n, "_deg")) return 0.01;
  if (ends_with(n, "_Nms")) return 1e-4;
  if (ends_with(n, "_Nm")) return 1e-5;
  if (ends_with(n, "_rad_s")) return 1e-3;
  return 1e-4;  // quaternions, manipulability, singular values and directions, damping
}

double Tolerances::of(const std::string& name, double peak) const {
  const auto it = abs.find(name);
  if (it != abs.end()) return it->second;
  const double floor = default_floor(name);
  if (floor == 0.0) return 0.0;
  return std::max(floor, rel * peak);
}

bool Comparison::agree() const {
  if (!problem.empty()) return false;
  for (const auto& s : signals)
    if (!s.ok()) return false;
  return true;
}

Comparison compare(const RunTable& a, const RunTable& b, const Tolerances& tol, const std::vector<std::string>& only,
                   const Window& w) {
  Comparison c;
  c.rows_a = a.rows();
  c.rows_b = b.rows();
  const auto* ta = a.col("t_s");
  const auto* tb = b.col("t_s");
  if (!ta || !tb || ta->empty() || tb->empty()) {
    c.problem = std::string(!ta || ta->empty() ? a.source : b.source) + ": no rows with a sim time (t_s)";
    return c;
  }
  c.from_s = std::max({ta->front(), tb->front(), w.from_s});
  c.to_s = std::min({ta->back(), tb->back(), w.to_s});
  if (c.from_s > c.to_s && (w.from_s > ta->front() || w.to_s < ta->back())) {
    c.problem = "no sim time of both runs within --from/--to";
    return c;
  }
  if (c.from_s > c.to_s) {
    c.problem = "no common sim time: " + a.source + " covers " + std::to_string(ta->front()) + ".." +
                std::to_string(ta->back()) + " s, " + b.source + " " + std::to_string(tb->front()) + ".." +
                std::to_string(tb->back()) + " s";
    return c;
  }
  // For each of A's rows in the common span: B's row at the same sim time (within 1e-9 s
  // or a millionth of a step), else B interpolated between its neighbours.
  struct At {
    std::size_t ia, lo, hi;
    double w;  ///< weight of hi
  };
  std::vector<At> at;
  std::size_t j = 0;
  for (std::size_t i = 0; i < ta->size(); ++i) {
    const double t = (*ta)[i];
    if (t < c.from_s - 1e-12 || t > c.to_s + 1e-12) continue;
    while (j + 1 < tb->size() && (*tb)[j + 1] <= t + 1e-9) ++j;
    if (std::abs((*tb)[j] - t) <= 1e-9) {
      at.push_back({i, j, j, 0.0});
    } else if (j + 1 < tb->size()) {
      const double weight = (t - (*tb)[j]) / ((*tb)[j + 1] - (*tb)[j]);
      at.push_back({i, j, j + 1, weight});
      c.interpolated = true;
    }
  }
  c.aligned = at.size();
  auto wanted = [&only](const std::string& n) {
    if (only.empty()) return true;
    for (const auto& g : only)
      if (::fnmatch(g.c_str(), n.c_str(), 0) == 0) return true;
    return false;
  };
  std::set<std::string> in_b(b.names.begin(), b.names.end());
  for (std::size_t k = 0; k < a.names.size(); ++k) {
    const std::string& n = a.names[k];
    if (n == "step" || n == "t_s" || !wanted(n)) continue;
    if (!in_b.count(n)) {
      c.only_a.push_back(n);
      continue;
    }
    const auto& xa = a.cols[k];
    const auto& xb = *b.col(n);
    SignalDiff d;
    d.name = n;
    double peak = 0;
    for (double v : xa)
      if (!std::isnan(v)) peak = std::max(peak, std::abs(v));
    d.tol = tol.of(n, peak);
    double sum2 = 0;
    for (const auto& p : at) {
      const double va = xa[p.ia];
      const double lo = xb[p.lo], hi = xb[p.hi];
      const double vb = p.w == 0.0 ? lo : lo + p.w * (hi - lo);
      if (std::isnan(va) || std::isnan(vb)) {
        if (std::isnan(va) != std::isnan(vb)) ++d.nan_mismatch;
        continue;
      }
      const double e = std::abs(va - vb);
      ++d.n;
      sum2 += e * e;
      if (e > d.max_abs) {
        d.max_abs = e;
        d.max_at_s = (*ta)[p.ia];
      }
      if (e > d.tol && d.first_out_s < 0) d.first_out_s = (*ta)[p.ia];
    }
    d.rms = d.n ? std::sqrt(sum2 / static_cast<double>(d.n)) : 0.0;
    c.signals.push_back(d);
  }
  std::set<std::string> in_a(a.names.begin(), a.names.end());
  for (const auto& n : b.names)
    if (n != "step" && n != "t_s" && wanted(n) && !in_a.count(n)) c.only_b.push_back(n);
  if (c.signals.empty() && c.problem.empty()) c.problem = "no signal in common to compare";
  return c;
}

std::string format_comparison(const Comparison& c, const RunTable& a, const RunTable& b) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "A: %s (%s, %zu rows)\nB: %s (%s, %zu rows)\n", a.source.c_str(), a.kind.c_str(),
                c.rows_a, b.source.c_str(), b.kind.c_str(), c.rows_b);
  out += line;
  if (!c.problem.empty()) return out + c.problem + "\n";
  std::snprintf(line, sizeof line, "aligned by sim time: %zu samples, t %.6g .. %.6g s%s\n\n", c.aligned, c.from_s, c.to_s,
                c.interpolated ? " (B interpolated at A's times)" : "");
  out += line;
  std::snprintf(line, sizeof line, "  %-28s %12s %12s %10s %12s %14s\n", "signal", "rms", "max", "at t, s", "tolerance",
                "first out, s");
  out += line;
  std::vector<const SignalDiff*> order;
  for (const auto& s : c.signals) order.push_back(&s);
  std::stable_sort(order.begin(), order.end(), [](const SignalDiff* x, const SignalDiff* y) { return !x->ok() && y->ok(); });
  std::size_t bad = 0;
  for (const auto* s : order) {
    if (!s->ok()) ++bad;
    char first[64];
    if (s->first_out_s >= 0) std::snprintf(first, sizeof first, "%.6g", s->first_out_s);
    else if (s->nan_mismatch) std::snprintf(first, sizeof first, "%zu gaps", s->nan_mismatch);
    else std::snprintf(first, sizeof first, "-");
    std::snprintf(line, sizeof line, "  %-28s %12.4g %12.4g %10.6g %12.4g %14s%s\n", s->name.c_str(), s->rms, s->max_abs,
                  s->max_at_s, s->tol, first, s->ok() ? "" : "  DIFFERS");
    out += line;
  }
  if (!c.only_a.empty() || !c.only_b.empty()) {
    out += "\n  not compared:";
    if (!c.only_a.empty()) out += " only in A: " + std::to_string(c.only_a.size()) + " (" + c.only_a.front() + (c.only_a.size() > 1 ? ", ..." : "") + ")";
    if (!c.only_b.empty()) out += " only in B: " + std::to_string(c.only_b.size()) + " (" + c.only_b.front() + (c.only_b.size() > 1 ? ", ..." : "") + ")";
    out += "\n";
  }
  std::snprintf(line, sizeof line, "\n%zu of %zu signals within tolerance\n", c.signals.size() - bad, c.signals.size());
  out += line;
  return out;
}

}  // namespace hil::review
