#include "hil/review/report.hpp"

#include "hil/cli/exit_codes.hpp"
#include "hil/cli/program.hpp"
#include "hil/review/plot.hpp"

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hil::review {

namespace fs = std::filesystem;

namespace {

std::string html(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string g(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string value_text(const nlohmann::json& v) {
  if (v.is_number_float()) return g(v.get<double>());
  if (v.is_array()) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ", ") + value_text(x);
    return "[" + s + "]";
  }
  if (v.is_string()) return v.get<std::string>();
  if (v.is_null()) return "-";
  return v.dump();
}

std::string row(const std::string& k, const std::string& v) { return "<tr><th>" + html(k) + "</th><td>" + html(v) + "</td></tr>\n"; }

}  // namespace

std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += k[(v >> 6) & 63];
    out += k[v & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16;
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += k[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

std::vector<Event> events(const RunTable& t, std::size_t limit) {
  std::vector<Event> out;
  const auto* time = t.col("t_s");
  if (!time) return out;
  std::size_t more = 0;
  auto add = [&](double ts, const std::string& what) {
    if (out.size() < limit) out.push_back({ts, what});
    else ++more;
  };
  const auto* safe = t.col("safe");
  const auto* faults = t.col("fault_bits");
  std::vector<std::pair<std::string, const std::vector<double>*>> rejects;
  for (const auto& n : t.names)
    if (n.rfind("rejected_", 0) == 0) rejects.emplace_back(n.substr(9), t.col(n));
  double last_safe = 0, last_faults = 0;
  std::vector<double> last_rej(rejects.size(), 0.0);
  for (std::size_t r = 0; r < t.rows(); ++r) {
    const double ts = (*time)[r];
    if (safe && !std::isnan((*safe)[r])) {
      if ((*safe)[r] != last_safe) add(ts, (*safe)[r] != 0 ? "SAFE entered" : "SAFE left");
      last_safe = (*safe)[r];
    }
    if (faults && !std::isnan((*faults)[r])) {
      if ((*faults)[r] != last_faults) {
        char b[64];
        std::snprintf(b, sizeof b, "fault bits 0x%llx -> 0x%llx", static_cast<unsigned long long>(last_faults),
                      static_cast<unsigned long long>((*faults)[r]));
        add(ts, b);
      }
      last_faults = (*faults)[r];
    }
    for (std::size_t i = 0; i < rejects.size(); ++i) {
      const double v = (*rejects[i].second)[r];
      if (std::isnan(v)) continue;
      if (v > last_rej[i]) add(ts, "rejected " + rejects[i].first + " +" + g(v - last_rej[i]));
      last_rej[i] = v;
    }
  }
  if (more) out.push_back({out.empty() ? 0.0 : out.back().t_s, std::to_string(more) + " more events not listed"});
  return out;
}

bool write_report(const RunTable& t, const std::string& file, std::string* why) {
  char tmpl[] = "/tmp/hil-report-XXXXXX";
  if (!::mkdtemp(tmpl)) {
    *why = "cannot create a temporary folder for the figures";
    return false;
  }
  const std::string tmp = tmpl;
  PlotOptions po;
  po.out_dir = tmp;
  po.svg = false;
  po.width_px = 1000;
  const auto figs = plot_run(t, po, why);
  std::error_code ec;
  if (figs.empty()) {
    fs::remove_all(tmp, ec);
    return false;
  }
  nlohmann::json sum;
  if (!t.summary_json.empty()) sum = nlohmann::json::parse(t.summary_json, nullptr, false);
  if (sum.is_discarded()) sum = nlohmann::json();
  std::string name = sum.contains("scenario") ? sum["scenario"].get<std::string>() : t.meta.count("scenario_name") ? t.meta.at("scenario_name") : t.source;

  std::string page = "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>hil report: " + html(name) +
                     "</title>\n<style>body{font-family:sans-serif;max-width:1050px;margin:2em auto;color:#222}"
                     "table{border-collapse:collapse;margin:0.5em 0}th,td{border:1px solid #ccc;padding:2px 8px;text-align:left;"
                     "font-size:90%}th{background:#f4f4f4}.ok{background:#dfd;padding:0.5em}.bad{background:#fdd;padding:0.5em}"
                     "img{max-width:100%}</style></head><body>\n";
  page += "<h1>" + html(name) + "</h1>\n<p>" + html(t.source) + " (" + html(t.kind) + ", " + std::to_string(t.rows()) +
          " rows)</p>\n";
  // The verdict.
  if (sum.contains("verdict")) {
    const auto& v = sum["verdict"];
    const std::string status = v.value("status", "?");
    page += std::string("<div class=\"") + (status == "ok" ? "ok" : "bad") + "\"><b>Verdict: " + html(status) + "</b>" +
            (v.value("reason", "").empty() ? "" : ": " + html(v.value("reason", ""))) + " (exit code " +
            value_text(v["exit_code"]) + (v.value("complete", false) ? ", complete" : ", incomplete") + ")</div>\n";
  } else {
    page += "<p>(a recording: no verdict of hil run)</p>\n";
  }
  if (!t.note.empty()) page += "<div class=\"bad\">Read up to the damage: " + html(t.note) + "</div>\n";
  // The result table.
  page += "<h2>Result</h2>\n<table>\n";
  if (!sum.is_null())
    for (auto it = sum.begin(); it != sum.end(); ++it)
      if (it.key() != "verdict" && it.key() != "health") page += row(it.key(), value_text(it.value()));
  page += "</table>\n";
  // The paper check hil run printed.
  page += "<h2>Paper check</h2>\n";
  page += t.paper_check.empty() ? std::string("<p>(none: the scenario expects no paper figures, or hil run did not check)</p>\n")
                                : "<pre>" + html(t.paper_check) + "</pre>\n";
  // Health.
  page += "<h2>Health</h2>\n";
  if (sum.contains("health")) {
    const auto& h = sum["health"];
    page += "<table>\n";
    for (auto it = h.begin(); it != h.end(); ++it)
      if (it.key() != "timing" && it.key() != "safe_episodes") page += row(it.key(), value_text(it.value()));
    page += "</table>\n<h3>SAFE episodes</h3>\n";
    if (h.contains("safe_episodes") && !h["safe_episodes"].empty()) {
      page += "<table><tr><th>from, s</th><th>to, s</th><th>reason</th></tr>\n";
      for (const auto& e : h["safe_episodes"])
        page += "<tr><td>" + value_text(e["from_s"]) + "</td><td>" + value_text(e["to_s"]) + "</td><td>" +
                html(e.value("reason", "")) + "</td></tr>\n";
      page += "</table>\n";
    } else {
      page += "<p>none</p>\n";
    }
    page += "<h3>Timing</h3>\n<table><tr><th>process</th><th>overruns</th><th>missed deadlines</th><th>set aside</th><th>refused</th></tr>\n";
    if (h.contains("timing"))
      for (const auto& p : h["timing"])
        page += "<tr><td>" + html(p.value("process", "")) + "</td><td>" + value_text(p["overruns"]) + "</td><td>" +
                value_text(p["missed_deadlines"]) + "</td><td>" + value_text(p["set_aside"]) + "</td><td>" +
                value_text(p["refused"]) + "</td></tr>\n";
    page += "</table>\n";
  } else {
    page += "<p>(no summary.json)</p>\n";
  }
  page += "<h3>Events (from the gateway's answers)</h3>\n";
  const auto ev = events(t);
  if (ev.empty()) {
    page += "<p>none: never SAFE, no fault bit, no command rejected</p>\n";
  } else {
    page += "<table><tr><th>t, s</th><th>event</th></tr>\n";
    for (const auto& e : ev) page += "<tr><td>" + g(e.t_s) + "</td><td>" + html(e.what) + "</td></tr>\n";
    page += "</table>\n";
  }
  // Figures.
  page += "<h2>Figures</h2>\n";
  for (const auto& f : figs)
    for (const auto& file_ : f.files)
      if (file_.size() > 4 && file_.compare(file_.size() - 4, 4, ".png") == 0)
        page += "<h3>" + html(f.title) + "</h3>\n<img alt=\"" + html(f.name) + "\" src=\"data:image/png;base64," +
                base64(read_bytes(file_)) + "\">\n";
  fs::remove_all(tmp, ec);
  // Versions.
  page += "<h2>Versions</h2>\n<table>\n" + row("report by", "hil " + cli::version());
  for (const char* k : {"hil_version", "git_commit", "start_time_utc", "end_time_utc", "end_reason", "hosts", "scenario_file",
                        "scenario_sha256", "clock", "domain", "partition"})
    if (t.meta.count(k)) page += row(std::string("recording ") + k, t.meta.at(k));
  page += "</table>\n</body></html>\n";
  const std::string part = file + ".tmp";
  {
    std::ofstream out(part, std::ios::binary);
    out << page;
    out.flush();
    if (!out) {
      *why = file + ": cannot write";
      fs::remove(part, ec);
      return false;
    }
  }
  fs::rename(part, file, ec);
  if (ec) {
    *why = file + ": cannot write: " + ec.message();
    return false;
  }
  return true;
}

}  // namespace hil::review
