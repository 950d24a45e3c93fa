#include "hil/config/config.hpp"

#include "text.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <locale>
#include <regex>
#include <set>
#include <sstream>

namespace hil::config {

struct DocState {
  std::string file;
  YAML::Node root;
  bool root_ok = true;  // false when the top level is not a mapping (already reported)
  std::vector<Issue> issues;
  std::set<std::string> read;       // subtrees consumed whole (scalars, sequences, ignored)
  std::set<std::string> opened;     // mappings/sequences whose children are checked one by one
  std::set<std::string> requested;  // every path an accessor asked for, present or not

  void record(const std::string& key, const std::string& expected, const std::string& found) {
    issues.push_back(Issue{file, key, expected, found});
  }
};

// ---------------------------------------------------------------- wording (text.hpp)

namespace detail {

// Locale-independent so a host program's LC_NUMERIC cannot change what parses.
std::string fmt(double v) {
  std::ostringstream o;
  o.imbue(std::locale::classic());
  o << std::setprecision(12) << v;
  return o.str();
}

std::string plural(std::size_t n, const std::string& noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

std::string size_desc(std::size_t lo, std::size_t hi, const std::string& noun) {
  if (lo == hi) return plural(lo, noun);
  if (hi == kUnbounded) return lo == 0 ? "a sequence of " + noun + "s" : "at least " + plural(lo, noun);
  if (lo == 0) return "at most " + plural(hi, noun);
  return std::to_string(lo) + " to " + std::to_string(hi) + " " + noun + "s";
}

std::string range_desc(const std::string& noun, Range r, const std::string& unit) {
  const std::string b = r.str();
  std::string s = noun;
  if (!b.empty()) s += (b[0] == '[' || b[0] == '(' ? " in " : " ") + b;
  if (!unit.empty()) s += b.empty() ? " (" + unit + ")" : " " + unit;
  return s;
}

std::string choice_desc(const std::vector<std::string>& allowed) {
  std::string s = "one of ";
  for (std::size_t i = 0; i < allowed.size(); ++i) s += (i ? " | " : "") + allowed[i];
  return s;
}

}  // namespace detail

using detail::choice_desc;
using detail::fmt;
using detail::kUnbounded;
using detail::plural;
using detail::range_desc;
using detail::size_desc;

std::string Range::str() const {
  const bool lo = std::isfinite(min);
  const bool hi = std::isfinite(max);
  if (lo && hi)
    return std::string(min_open ? "(" : "[") + fmt(min) + ", " + fmt(max) + (max_open ? ")" : "]");
  if (lo) return std::string(min_open ? "> " : ">= ") + fmt(min);
  if (hi) return std::string(max_open ? "< " : "<= ") + fmt(max);
  return "";
}

namespace {

std::string join(const std::string& path, const std::string& key) {
  if (key.empty()) return path;
  return path.empty() ? key : path + "." + key;
}

std::string element(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}


// YAML 1.2 core schema forms only (no 0x/0o, no YAML 1.1 sexagesimal or underscores).
const std::regex& float_re() {
  static const std::regex re(R"(^[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?$)");
  return re;
}
const std::regex& int_re() {
  static const std::regex re(R"(^[-+]?[0-9]+$)");
  return re;
}
const std::regex& nonfinite_re() {
  static const std::regex re(R"(^([-+]?\.(inf|Inf|INF)|\.(nan|NaN|NAN))$)");
  return re;
}

bool looks_numeric(const std::string& s) {
  return std::regex_match(s, float_re()) || std::regex_match(s, nonfinite_re());
}

// Plain (unquoted) scalars carry tag "?"; quoted ones "!". An explicit !!int or
// !!float is an unambiguous request for a number, so it is accepted too.
bool is_plain(const YAML::Node& n) {
  const std::string& t = n.Tag();
  return t == "?" || t == "tag:yaml.org,2002:int" || t == "tag:yaml.org,2002:float";
}

std::string shorten(const std::string& s) {
  std::string out;
  for (char ch : s) {
    if (ch == '\n') {
      out += "\\n";
    } else {
      out += ch;
    }
  }
  if (out.size() > 40) out = out.substr(0, 37) + "...";
  return out;
}

// The "found" half of a message: numbers as written, strings quoted, structures by kind.
std::string describe(const YAML::Node& n) {
  if (!n.IsDefined()) return "missing";
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "null";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Sequence:
      return "a sequence";
    case YAML::NodeType::Scalar:
      break;
    default:
      return "missing";
  }
  const std::string& s = n.Scalar();
  if (is_plain(n)) {
    return looks_numeric(s) ? s : "'" + shorten(s) + "'";
  }
  // A quoted "1.5" or "true" is a string in YAML; say so, the quotes are easy to miss.
  const bool tricky = looks_numeric(s) || s == "true" || s == "false";
  return "'" + shorten(s) + "'" + (tricky ? " (quoted, so a string)" : "");
}

// For a sequence that was expected: a bare scalar "3" next to "3 numbers" would mislead.
std::string describe_not_sequence(const YAML::Node& n) {
  return n.IsScalar() ? describe(n) + " (not a sequence)" : describe(n);
}


std::optional<YAML::Node> find(const YAML::Node* map, const std::string& key) {
  // Iterate instead of operator[]: it cannot insert, and never throws on odd node kinds.
  if (map == nullptr || !map->IsMap()) return std::nullopt;
  for (const auto& kv : *map) {
    if (kv.first.IsScalar() && kv.first.Scalar() == key) return kv.second;
  }
  return std::nullopt;
}

// What an accessor needs of its Node; passed by the member functions so the
// helpers below need no access to Node's private parts.
struct Ctx {
  DocState& doc;
  const YAML::Node* node;
  const std::string& path;
  bool quiet;
};

// Looks `key` up and marks it requested and read; records "missing" when
// required. Returns the value node when present.
std::optional<YAML::Node> fetch(const Ctx& c, const std::string& key, bool required,
                                const std::string& expected) {
  const std::string p = join(c.path, key);
  c.doc.requested.insert(p);
  c.doc.read.insert(p);
  auto v = find(c.node, key);
  if (!v && required && !c.quiet) c.doc.record(p, expected, "missing");
  return v;
}

bool check_number(DocState& doc, const std::string& p, const YAML::Node& n, Range r,
                  const std::string& unit, double& out) {
  const std::string exp = range_desc("number", r, unit);
  if (!n.IsScalar() || !is_plain(n)) {
    doc.record(p, exp, describe(n));
    return false;
  }
  const std::string& s = n.Scalar();
  if (std::regex_match(s, nonfinite_re())) {
    doc.record(p, "finite " + exp, s);
    return false;
  }
  if (!std::regex_match(s, float_re())) {
    doc.record(p, exp, describe(n));
    return false;
  }
  std::istringstream in(s);
  in.imbue(std::locale::classic());
  double x = 0.0;
  in >> x;
  if (in.fail() || !std::isfinite(x)) {  // overflow such as 1e999
    doc.record(p, "finite " + exp, s);
    return false;
  }
  if (!r.contains(x)) {
    doc.record(p, exp, s);
    return false;
  }
  out = x;
  return true;
}

bool check_integer(DocState& doc, const std::string& p, const YAML::Node& n, Range r,
                   std::int64_t& out) {
  const std::string exp = range_desc("integer", r, "");
  if (!n.IsScalar() || !is_plain(n)) {
    doc.record(p, exp, describe(n));
    return false;
  }
  const std::string& s = n.Scalar();
  if (!std::regex_match(s, int_re())) {
    doc.record(p, exp, describe(n));  // 2.5 shows as 2.5, abc as 'abc'
    return false;
  }
  const char* first = s.data() + (s[0] == '+' ? 1 : 0);  // from_chars rejects a '+' sign
  std::int64_t x = 0;
  const auto res = std::from_chars(first, s.data() + s.size(), x);
  if (res.ec != std::errc() || res.ptr != s.data() + s.size()) {
    doc.record(p, exp, s);
    return false;
  }
  if (!r.contains(static_cast<double>(x))) {
    doc.record(p, exp, s);
    return false;
  }
  out = x;
  return true;
}

bool check_boolean(DocState& doc, const std::string& p, const YAML::Node& n, bool& out) {
  // Only true/false: YAML 1.1 readers take yes/no/on/off, so those would mean
  // different things to different tools.
  if (n.IsScalar() && is_plain(n) && (n.Scalar() == "true" || n.Scalar() == "false")) {
    out = n.Scalar() == "true";
    return true;
  }
  doc.record(p, "true or false", describe(n));
  return false;
}

bool check_text(DocState& doc, const std::string& p, const YAML::Node& n,
                const std::string& exp, std::string& out) {
  if (!n.IsScalar()) {
    doc.record(p, exp, describe(n));
    return false;
  }
  out = n.Scalar();
  return true;
}


double read_number(const Ctx& c, const std::string& key, const double* def, Range r,
                   const std::string& unit) {
  const double fallback = def ? *def : 0.0;
  auto v = fetch(c, key, def == nullptr, range_desc("number", r, unit));
  double x = fallback;
  if (v && check_number(c.doc, join(c.path, key), *v, r, unit, x)) return x;
  return fallback;
}

std::int64_t read_integer(const Ctx& c, const std::string& key, const std::int64_t* def,
                          Range r) {
  const std::int64_t fallback = def ? *def : 0;
  auto v = fetch(c, key, def == nullptr, range_desc("integer", r, ""));
  std::int64_t x = fallback;
  if (v && check_integer(c.doc, join(c.path, key), *v, r, x)) return x;
  return fallback;
}

bool read_boolean(const Ctx& c, const std::string& key, const bool* def) {
  const bool fallback = def ? *def : false;
  auto v = fetch(c, key, def == nullptr, "true or false");
  bool x = fallback;
  if (v && check_boolean(c.doc, join(c.path, key), *v, x)) return x;
  return fallback;
}

std::string read_text(const Ctx& c, const std::string& key, const std::string* def) {
  const std::string fallback = def ? *def : std::string();
  auto v = fetch(c, key, def == nullptr, "a string");
  std::string x;
  if (v && check_text(c.doc, join(c.path, key), *v, "a string", x)) return x;
  return fallback;
}

std::string read_choice(const Ctx& c, const std::string& key, const std::string* def,
                        const std::vector<std::string>& allowed) {
  const std::string fallback = def ? *def : (allowed.empty() ? std::string() : allowed.front());
  const std::string exp = choice_desc(allowed);
  auto v = fetch(c, key, def == nullptr, exp);
  if (!v) return fallback;
  std::string x;
  if (!check_text(c.doc, join(c.path, key), *v, exp, x)) return fallback;
  if (std::find(allowed.begin(), allowed.end(), x) == allowed.end()) {
    c.doc.record(join(c.path, key), exp, describe(*v));
    return fallback;
  }
  return x;
}

std::vector<double> read_numbers(const Ctx& c, const std::string& key,
                                 const std::vector<double>* def, std::size_t lo, std::size_t hi,
                                 Range r, const std::string& unit) {
  const std::vector<double> fallback = def ? *def : std::vector<double>(lo, 0.0);
  const std::string p = join(c.path, key);
  const std::string exp = range_desc(size_desc(lo, hi, "number"), r, unit);
  auto v = fetch(c, key, def == nullptr, exp);
  if (!v) return fallback;
  if (!v->IsSequence()) {
    c.doc.record(p, exp, describe_not_sequence(*v));
    return fallback;
  }
  bool ok = true;
  if (v->size() < lo || v->size() > hi) {
    c.doc.record(p, exp, std::to_string(v->size()));
    ok = false;
  }
  // Elements are checked even after a size problem, so all mistakes show at once.
  std::vector<double> out;
  for (std::size_t i = 0; i < v->size(); ++i) {
    double x = 0.0;
    ok = check_number(c.doc, element(p, i), (*v)[i], r, unit, x) && ok;
    out.push_back(x);
  }
  return ok ? out : fallback;
}

// Levenshtein distance, for "did you mean" hints on unknown keys.
std::size_t distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// A key some component asked for under `parent` but the file lacks, close to
// `key`: the likely intended spelling (its default was used silently).
std::string suggestion(const DocState& s, const YAML::Node& map, const std::string& parent,
                       const std::string& key) {
  const std::string prefix = parent.empty() ? "" : parent + ".";
  std::string best;
  std::size_t best_d = 3;  // farther than 2 edits is rarely a typo
  for (const auto& r : s.requested) {
    if (r.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string name = r.substr(prefix.size());
    if (name.empty() || name.find_first_of(".[") != std::string::npos) continue;
    if (find(&map, name)) continue;
    const std::size_t d = distance(key, name);
    if (d < best_d && d < std::max<std::size_t>(name.size(), 2)) {
      best_d = d;
      best = name;
    }
  }
  return best;
}

void walk(const DocState& s, const YAML::Node& n, const std::string& path,
          std::vector<Issue>& out) {
  if (n.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : n) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "<" + describe(kv.first) + ">";
      const std::string p = join(path, key);
      if (!seen.insert(key).second) {
        // yaml-cpp keeps both; readers would silently see only the first.
        out.push_back(Issue{s.file, p, "each key once", "a duplicate"});
        continue;
      }
      if (s.read.count(p)) continue;
      if (s.opened.count(p)) {
        walk(s, kv.second, p, out);
        continue;
      }
      const std::string hint = suggestion(s, n, path, key);
      out.push_back(Issue{s.file, p,
                          hint.empty() ? "a known key" : "a known key (did you mean '" + hint + "'?)",
                          "unknown key"});
    }
  } else if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string p = element(path, i);
      if (!s.read.count(p) && s.opened.count(p)) walk(s, n[i], p, out);
    }
  }
}

std::string at(const YAML::Mark& m) {
  if (m.is_null()) return "";
  return " at line " + std::to_string(m.line + 1) + ", column " + std::to_string(m.column + 1);
}

Issue too_large(const std::string& file, const std::string& found) {
  return Issue{file, "", "a YAML file of at most 1 MiB (" + std::to_string(kMaxFileBytes) + " bytes)", found};
}

// Streams the parser's events and stops at the first container nested deeper than
// kMaxDepth or holding more than kMaxEntries entries: the tree is never built for such
// a file, so the refusal costs one partial scan.
class ShapeCheck : public YAML::EventHandler {
 public:
  struct Refused {
    Issue issue;
  };
  explicit ShapeCheck(std::string file) : file_(std::move(file)) {}

  void OnDocumentStart(const YAML::Mark&) override { stack_.clear(); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t) override { child(m, ""); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { child(m, ""); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t, const std::string& v) override {
    child(m, v);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    open(m, false);
  }
  void OnSequenceEnd() override { stack_.pop_back(); }
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    open(m, true);
  }
  void OnMapEnd() override { stack_.pop_back(); }

 private:
  struct Level {
    bool map = false;
    std::size_t children = 0;  // events below this level (a map's keys and values)
    std::string key;           // map: the key whose value comes next
    std::string path;
  };

  // Path of the next child of the innermost container.
  std::string child_path() const {
    if (stack_.empty()) return "";
    const Level& l = stack_.back();
    if (l.map) return l.path.empty() ? l.key : l.path + "." + l.key;
    return l.path + "[" + std::to_string(l.children) + "]";
  }

  void child(const YAML::Mark& m, const std::string& scalar) {
    if (stack_.empty()) return;
    Level& l = stack_.back();
    const std::size_t entries = l.map ? l.children / 2 + 1 : l.children + 1;
    if (entries > kMaxEntries)
      throw Refused{Issue{file_, l.path,
                          std::string("a ") + (l.map ? "mapping" : "sequence") + " of at most " +
                              std::to_string(kMaxEntries) + " entries",
                          "more" + at(m)}};
    if (l.map && l.children % 2 == 0) l.key = scalar;  // a key; its value follows
    ++l.children;
  }

  void open(const YAML::Mark& m, bool map) {
    const std::string path = child_path();
    if (stack_.size() >= kMaxDepth)
      throw Refused{Issue{file_, path, "nesting at most " + std::to_string(kMaxDepth) + " levels deep",
                          "deeper" + at(m)}};
    child(m, "");
    stack_.push_back(Level{map, 0, "", path});
  }

  std::string file_;
  std::vector<Level> stack_;
};

void check_shape(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  ShapeCheck shape(name);
  try {
    while (parser.HandleNextDocument(shape)) {
    }
  } catch (const ShapeCheck::Refused& r) {
    throw ConfigError({r.issue});
  }
}

// Every problem up to a screenful; the rest are counted (all stay in issues()).
constexpr std::size_t kListedIssues = 50;

std::string refusal(const std::vector<Issue>& issues) {
  std::string m = "configuration refused (" + plural(issues.size(), "problem") + "):";
  for (std::size_t i = 0; i < issues.size() && i < kListedIssues; ++i) m += "\n" + issues[i].str();
  if (issues.size() > kListedIssues) m += "\n... and " + plural(issues.size() - kListedIssues, "more problem");
  return m;
}

// A constructor's refusal: one line for one problem, all of them for more.
std::string refusal(const std::string& where, const std::vector<Issue>& issues) {
  std::string m = where + ": ";
  if (issues.size() != 1) m += plural(issues.size(), "problem") + ": ";
  for (std::size_t i = 0; i < issues.size(); ++i) m += (i ? "; " : "") + issues[i].str();
  return m;
}

}  // namespace

// ---------------------------------------------------------------- Issue, error

std::string Issue::str() const {
  if (file.empty()) return "expected " + expected + ", got " + found + (key.empty() ? "" : " (" + key + ")");
  return file + ": " + (key.empty() ? "" : key + ": ") + "expected " + expected + ", found " +
         found;
}

ConfigError::ConfigError(std::vector<Issue> issues)
    : std::invalid_argument(refusal(issues)), issues_(std::move(issues)) {}

ConfigError::ConfigError(const std::string& where, std::vector<Issue> issues)
    : std::invalid_argument(refusal(where, issues)), issues_(std::move(issues)) {}

void refuse(const std::string& where, std::vector<Issue> issues) {
  if (!issues.empty()) throw ConfigError(where, std::move(issues));
}

// ---------------------------------------------------------------- Node

Node::Node(std::shared_ptr<DocState> doc, std::shared_ptr<YAML::Node> node, std::string path)
    : doc_(std::move(doc)), node_(std::move(node)), path_(std::move(path)) {}


bool Node::has(const std::string& key) const { return find(node_.get(), key).has_value(); }

bool Node::present() const { return node_ != nullptr; }

bool Node::is_scalar(const std::string& key) const {
  const auto v = find(node_.get(), key);
  return v && v->IsScalar();
}

double Node::number(const std::string& key, Range r, const std::string& unit) const {
  const Ctx c{*doc_, node_.get(), path_, quiet_};
  return read_number(c, key, nullptr, r, unit);
}

double Node::number(const std::string& key, double def, Range r, const std::string& unit) const {
  const Ctx c{*doc_, node_.get(), path_, quiet_};
  return read_number(c, key, &def, r, unit);
}

std::int64_t Node::integer(const std::string& key, Range r) const {
  const Ctx c{*doc_, node_.get(), path_, quiet_};
  return read_integer(c, key, nullptr, r);
}

std::int64_t Node::integer(const std::string& key, std::int64_t def, Range r) const {
  const Ctx c{*doc_, node_.get(), path_, quiet_};
  return read_integer(c, key, &def, r);
}

bool Node::boolean(const std::string& key) const {
  const Ctx c{*doc_, node_.get(), path_, quiet_};
  return read_boolean(c, key, nullptr);
}

bool Node::boolean(const std::string& key, bool def) const {
  const Ctx c{*doc_, node_.get(), path_, quiet_};
  return read_boolean(c, key, &def);
}

std::string Node::text(const std::string& key) const {
  const Ctx c{*doc_, node_.get(), path_, quiet_};
  return read_text(c, key, nullptr);
}

std::string Node::text(const std::string& key, const std::string& def) const {
  const Ctx c{*doc_, node_.get(), path_, quiet_};
  return read_text(c, key, &def);
}

std::string Node::choice(const std::string& key, const std::vector<std::string>& allowed) const {
  const Ctx c{*doc_, node_.get(), path_, quiet_};
  return read_choice(c, key, nullptr, allowed);
}

std::string Node::choice(const std::string& key, const std::string& def,
                         const std::vector<std::string>& allowed) const {
  const Ctx c{*doc_, node_.get(), path_, quiet_};
  return read_choice(c, key, &def, allowed);
}

std::vector<double> Node::numbers(const std::string& key, std::size_t size_min,
                                  std::size_t size_max, Range r, const std::string& unit) const {
  const Ctx c{*doc_, node_.get(), path_, quiet_};
  return read_numbers(c, key, nullptr, size_min, size_max, r, unit);
}

std::vector<double> Node::numbers(const std::string& key, const std::vector<double>& def,
                                  std::size_t size_min, std::size_t size_max, Range r,
                                  const std::string& unit) const {
  const Ctx c{*doc_, node_.get(), path_, quiet_};
  return read_numbers(c, key, &def, size_min, size_max, r, unit);
}

Eigen::VectorXd Node::vector(const std::string& key, std::size_t size, Range r,
                             const std::string& unit) const {
  const Ctx c{*doc_, node_.get(), path_, quiet_};
  const auto v = read_numbers(c, key, nullptr, size, size, r, unit);
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

Eigen::VectorXd Node::vector(const std::string& key, const Eigen::VectorXd& def, Range r,
                             const std::string& unit) const {
  const Ctx c{*doc_, node_.get(), path_, quiet_};
  const std::vector<double> d(def.data(), def.data() + def.size());
  const auto n = static_cast<std::size_t>(def.size());
  const auto v = read_numbers(c, key, &d, n, n, r, unit);
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

std::vector<std::string> Node::texts(const std::string& key,
                                     const std::vector<std::string>& def) const {
  const Ctx c{*doc_, node_.get(), path_, quiet_};
  const std::string p = join(path_, key);
  auto v = fetch(c, key, false, "a sequence of strings");
  if (!v) return def;
  if (!v->IsSequence()) {
    doc_->record(p, "a sequence of strings", describe_not_sequence(*v));
    return def;
  }
  bool ok = true;
  std::vector<std::string> out;
  for (std::size_t i = 0; i < v->size(); ++i) {
    std::string s;
    ok = check_text(*doc_, element(p, i), (*v)[i], "a string", s) && ok;
    out.push_back(s);
  }
  return ok ? out : def;
}

Node Node::child(const std::string& key) const {
  const std::string p = join(path_, key);
  doc_->requested.insert(p);
  Node out(doc_, nullptr, p);
  out.quiet_ = true;  // whatever goes wrong here is reported once, below
  auto v = find(node_.get(), key);
  if (!v) {
    if (!quiet_) doc_->record(p, "a mapping", "missing");
    return out;
  }
  if (!v->IsMap()) {
    doc_->record(p, "a mapping", describe(*v));
    doc_->read.insert(p);  // reported already; not also "unknown"
    return out;
  }
  doc_->opened.insert(p);
  out.node_ = std::make_shared<YAML::Node>(*v);
  out.quiet_ = false;
  return out;
}

Node Node::optional_child(const std::string& key) const {
  const std::string p = join(path_, key);
  doc_->requested.insert(p);
  Node out(doc_, nullptr, p);
  out.quiet_ = quiet_;
  auto v = find(node_.get(), key);
  if (!v) return out;
  if (!v->IsMap()) {
    doc_->record(p, "a mapping", describe(*v));
    doc_->read.insert(p);
    out.quiet_ = true;
    return out;
  }
  doc_->opened.insert(p);
  out.node_ = std::make_shared<YAML::Node>(*v);
  return out;
}

std::vector<Node> Node::list(const std::string& key, std::size_t size_min,
                             std::size_t size_max) const {
  const std::string p = join(path_, key);
  const std::string exp = size_desc(size_min, size_max, "mapping");
  doc_->requested.insert(p);
  std::vector<Node> out;
  auto filler = [&](std::size_t i) {
    Node n(doc_, nullptr, element(p, i));
    n.quiet_ = true;
    out.push_back(n);
  };
  auto v = find(node_.get(), key);
  if (!v || !v->IsSequence()) {
    if (v) {
      doc_->record(p, exp, describe_not_sequence(*v));
      doc_->read.insert(p);
    } else if (!quiet_) {
      doc_->record(p, exp, "missing");
    }
    for (std::size_t i = 0; i < size_min; ++i) filler(i);
    return out;
  }
  doc_->opened.insert(p);
  const std::size_t n = v->size();
  if (n < size_min || n > size_max) doc_->record(p, exp, std::to_string(n));
  for (std::size_t i = 0; i < n; ++i) {
    const std::string pi = element(p, i);
    const YAML::Node e = (*v)[i];
    if (i >= size_max) {
      doc_->read.insert(pi);  // covered by the size issue above
    } else if (!e.IsMap()) {
      doc_->record(pi, "a mapping", describe(e));
      doc_->read.insert(pi);
      filler(i);
    } else {
      doc_->opened.insert(pi);
      out.push_back(Node(doc_, std::make_shared<YAML::Node>(e), pi));
    }
  }
  for (std::size_t i = n; i < size_min; ++i) filler(i);
  return out;
}

void Node::fail(const std::string& key, const std::string& expected,
                const std::string& found) const {
  doc_->record(join(path_, key), expected, found);
}

void Node::ignore(const std::string& key) const { doc_->read.insert(join(path_, key)); }

std::size_t Node::issue_count() const { return doc_->issues.size(); }

bool Node::reported(const std::string& key) const {
  // a is b, or a path below b ("b.x", "b[0]").
  const auto within = [](const std::string& a, const std::string& b) {
    if (b.empty()) return true;
    return a.compare(0, b.size(), b) == 0 && (a.size() == b.size() || a[b.size()] == '.' || a[b.size()] == '[');
  };
  for (const auto& i : doc_->issues)
    if (!i.key.empty() && (within(i.key, key) || within(key, i.key))) return true;
  return false;
}

const std::string& Node::file() const { return doc_->file; }

// ---------------------------------------------------------------- Document

Document Document::load(const std::string& file) {
  // Checked first: an ifstream opens a directory and then just reads nothing.
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) {
    throw ConfigError({Issue{file, "", "a readable YAML file",
                             std::string("cannot open: ") + std::strerror(EISDIR)}});
  }
  // Refused before reading: the size alone is enough to say no.
  const auto size = std::filesystem::file_size(file, ec);
  if (!ec && size > kMaxFileBytes) throw ConfigError({too_large(file, std::to_string(size) + " bytes")});
  errno = 0;
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    const int e = errno;
    throw ConfigError({Issue{file, "", "a readable YAML file",
                             std::string("cannot open: ") + std::strerror(e ? e : ENOENT)}});
  }
  // Bounded read: a pipe or a device has no size to check first.
  std::string text;
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    text.append(buf, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxFileBytes)
      throw ConfigError({too_large(file, "more than " + std::to_string(kMaxFileBytes) + " bytes")});
  }
  if (in.bad()) {
    const int e = errno;
    throw ConfigError({Issue{file, "", "a readable YAML file",
                             std::string("cannot read: ") + std::strerror(e ? e : EIO)}});
  }
  return parse(text, file);
}

Document Document::parse(const std::string& text, const std::string& name) {
  if (text.size() > kMaxFileBytes) throw ConfigError({too_large(name, std::to_string(text.size()) + " bytes")});
  auto s = std::make_shared<DocState>();
  s->file = name;
  std::vector<YAML::Node> docs;
  try {
    check_shape(text, name);  // depth and length, before any tree is built
    docs = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError({Issue{name, "", "valid YAML", "a syntax error" + at(e.mark) + ": " + e.msg}});
  }
  if (docs.size() > 1) {
    s->record("", "one YAML document", std::to_string(docs.size()) + " (separated by ---)");
  }
  if (!docs.empty()) s->root = docs.front();
  // An empty file is an empty mapping: every required key then reports missing.
  if (s->root.IsDefined() && !s->root.IsNull() && !s->root.IsMap()) {
    s->record("", "a mapping at the top level", describe(s->root));
    s->root_ok = false;
  }
  return Document(s);
}

Node Document::root() const {
  Node n(state_, state_->root_ok ? std::make_shared<YAML::Node>(state_->root) : nullptr, "");
  n.quiet_ = !state_->root_ok;
  return n;
}

const std::string& Document::file() const { return state_->file; }

void Document::ignore_sections(std::initializer_list<std::string> sections) const {
  for (const auto& sec : sections) state_->read.insert(sec);
}

std::vector<Issue> Document::issues() const {
  std::vector<Issue> out;
  std::set<std::string> seen;  // a file may hold 100000 entries, each with an issue
  for (const auto& i : state_->issues)
    if (seen.insert(i.key + '\0' + i.expected + '\0' + i.found).second) out.push_back(i);
  if (state_->root_ok && !state_->read.count("")) walk(*state_, state_->root, "", out);
  return out;
}

void Document::finish() const {
  auto all = issues();
  if (!all.empty()) throw ConfigError(std::move(all));
}

}  // namespace hil::config
