// The three visitors of params.hpp: Reader (YAML -> struct, through Node's strict
// accessors), Checker (struct built in code -> issues in the reader's words) and
// Describer (declarations -> rows for the key tables and the generated tests).
#include "hil/config/params.hpp"

#include "text.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace hil::config {

namespace {

using detail::choice_desc;
using detail::fmt;
using detail::plural;
using detail::range_desc;
using detail::size_desc;

std::string join(const std::string& path, const std::string& key) {
  if (key.empty()) return path;
  return path.empty() ? key : path + "." + key;
}

// The bounds in the unit inside: compared with the value as stored, so a value read
// as y * scale is inside exactly when y was.
Range scaled(Range r, double s) {
  Range o = r;
  o.min = r.min * s;
  o.max = r.max * s;
  return o;
}

// "-" marks a dimensionless key in the tables; messages leave it out.
const char* said(const Unit& u) { return std::string(u.name) == "-" ? "" : u.name; }

std::string vec_text(const Eigen::VectorXd& v, double scale) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + fmt(v[i] / scale);
  return s + "]";
}

std::string size_text(Size n, const std::string& noun) {
  if (n.dim) return std::string(n.dim) + " " + noun + "s";
  return size_desc(n.min, n.max, noun);
}

// Messages give the size as a number ("4 numbers"), the tables by its name ("N numbers").
std::string vector_expected(Size n, Range r, const Unit& u) {
  return range_desc(size_desc(n.min, n.max, "number"), r, said(u));
}

std::string unit_expected(Eigen::Index size, double tol) {
  return std::string(size == 4 ? "a unit quaternion" : "a unit vector") + " (norm 1 +- " + fmt(tol) + ")";
}

std::string hex(std::int64_t x) {
  std::ostringstream o;
  o << "0x" << std::uppercase << std::hex << x;
  return o.str();
}

std::string yaml_quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("''") : std::string(1, c);
  return o + "'";
}

// ================================================================= Reader

class Reader final : public Visitor {
 public:
  explicit Reader(const Node& root) { nodes_.push_back(root); }

 protected:
  void do_number(const char* key, double& x, Range r, const Unit& u, const char*, const Opt& o) override {
    if (skip(key)) return;
    const Node& n = cur();
    const std::size_t before = n.issue_count();
    const double y = required(o) ? n.number(key, r, said(u)) : n.number(key, x / u.scale, r, said(u));
    if (n.has(key) && n.issue_count() == before) x = y * u.scale;
  }

  void do_optional_number(const char* key, std::optional<double>& x, Range r, const Unit& u, const char*) override {
    if (skip(key)) return;
    const Node& n = cur();
    if (!n.has(key)) return;
    const std::size_t before = n.issue_count();
    const double y = n.number(key, r, said(u));
    if (n.issue_count() == before) x = y * u.scale;
  }

  void do_integer(const char* key, std::int64_t& x, Range r, const char*, const Opt& o) override {
    if (skip(key)) return;
    const Node& n = cur();
    if (o.hex) {
      if (!n.has(key) && required(o)) n.integer(key, r);  // "missing"
      read_hex(key, r, x);
      return;
    }
    const std::size_t before = n.issue_count();
    const std::int64_t y = required(o) ? n.integer(key, r) : n.integer(key, x, r);
    if (n.has(key) && n.issue_count() == before) x = y;
  }

  void do_optional_integer(const char* key, std::optional<std::int64_t>& x, Range r, const char*,
                           const Opt& o) override {
    if (skip(key)) return;
    const Node& n = cur();
    if (!n.has(key)) return;
    std::int64_t y = x.value_or(0);
    if (o.hex) {
      if (read_hex(key, r, y)) x = y;
      return;
    }
    const std::size_t before = n.issue_count();
    y = n.integer(key, r);
    if (n.issue_count() == before) x = y;
  }

  void do_boolean(const char* key, bool& x, const char*) override {
    if (skip(key)) return;
    x = cur().boolean(key, x);
  }

  void do_text(const char* key, std::string& x, const char*, const Opt& o) override {
    if (skip(key)) return;
    const Node& n = cur();
    const std::size_t before = n.issue_count();
    const std::string y = required(o) ? n.text(key) : n.text(key, x);
    if (n.has(key) && n.issue_count() == before) x = y;
  }

  void do_texts(const char* key, std::vector<std::string>& x, const char*) override {
    if (skip(key)) return;
    x = cur().texts(key, x);
  }

  void do_choice(const char* key, std::size_t& index, const std::vector<std::string>& names, const char*,
                 const Opt& o, bool* present) override {
    if (skip(key)) return;
    const Node& n = cur();
    if (present && !n.has(key)) {
      n.ignore(key);  // asked for: a near miss still gets its "did you mean"
      *present = false;
      return;
    }
    const std::size_t before = n.issue_count();
    const std::string def = index < names.size() ? names[index] : names.front();
    const std::string y = required(o) || present ? n.choice(key, names) : n.choice(key, def, names);
    if (!n.has(key) || n.issue_count() != before) return;
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == y) index = i;
    if (present) *present = true;
  }

  void do_vector(const char* key, Eigen::VectorXd& x, Size sz, Range r, const Unit& u, const char*,
                 const Opt& o) override {
    if (skip(key)) return;
    Eigen::VectorXd y;
    if (!read_numbers(key, x, sz, r, u, o, y)) return;
    if (o.unit_norm > 0.0) {
      // Six typed digits are accepted within the tolerance and made exactly unit.
      if (std::abs(y.norm() - 1.0) > o.unit_norm) {
        cur().fail(key, unit_expected(y.size(), o.unit_norm), "norm " + fmt(y.norm()));
        return;
      }
      y = y / y.norm();
    }
    x = y;
  }

  void do_vector_into(const char* key, Size sz, Range r, const Unit& u, const char*,
                      const std::function<void(const Eigen::VectorXd&)>& store) override {
    if (skip(key)) return;
    Eigen::VectorXd y;
    if (read_numbers(key, Eigen::VectorXd(), sz, r, u, Opt{}, y)) store(y);
  }

  void do_interval(const char* key, double& lo, double& hi, Range r, const Unit& u, const char*) override {
    if (skip(key)) return;
    Eigen::VectorXd y;
    if (!read_numbers(key, Eigen::Vector2d(lo, hi), Size::exactly(2), r, u, Opt{}, y)) return;
    if (!(y[0] < y[1])) {
      cur().fail(key, "[min, max] with min < max", "[" + fmt(y[0] / u.scale) + ", " + fmt(y[1] / u.scale) + "]");
      return;
    }
    lo = y[0];
    hi = y[1];
  }

  void do_inertia(const char* key, Eigen::Matrix3d& J, Range r, const Unit& u, const char*) override {
    if (skip(key)) return;
    const Node& n = cur();
    const std::size_t before = n.issue_count();
    const std::vector<double> j =
        n.numbers(key, {J(0, 0) / u.scale, J(1, 1) / u.scale, J(2, 2) / u.scale}, 3, 9, r, said(u));
    if (!n.has(key) || n.issue_count() != before) return;
    if (j.size() == 3) {
      J = Eigen::Vector3d(j[0], j[1], j[2]).asDiagonal();
    } else if (j.size() == 9) {
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) J(a, b) = j[static_cast<std::size_t>(3 * a + b)];
    } else {
      n.fail(key, "3 (diagonal) or 9 (row-major) numbers", std::to_string(j.size()) + " numbers");
      return;
    }
    J *= u.scale;
  }

  void do_section(const char* key, const char*, bool required, bool* present,
                  const std::function<void()>& body) override {
    if (skip(key)) return;
    const Node& n = cur();
    if (!required && !n.has(key)) {
      n.optional_child(key);  // asked for (hints), and its keys keep their defaults
      if (present) *present = false;
      return;
    }
    nodes_.push_back(required ? n.child(key) : n.optional_child(key));
    if (present) *present = nodes_.back().present();
    body();
    nodes_.pop_back();
  }

  void do_list(const char* key, const char*, Size sz, std::size_t& count,
               const std::function<void(std::size_t)>& resize,
               const std::function<void(std::size_t)>& element) override {
    if (skip(key)) return;
    const Node& n = cur();
    if ((sz.min == 0 || sz.empty_ok) && !n.has(key)) {
      n.ignore(key);
      return;
    }
    const std::vector<Node> items = n.list(key, sz.min, sz.max);
    count = items.size();
    resize(count);
    for (std::size_t i = 0; i < items.size(); ++i) {
      nodes_.push_back(items[i]);
      element(i);
      nodes_.pop_back();
    }
  }

  void do_when(bool active, const char* key, const char* value, const std::function<void()>& body) override {
    if (active || !refusing_.empty()) {
      body();
      return;
    }
    // Given while it does not apply: refused by name rather than as an unknown key.
    refusing_.push_back({std::string(key) + " is " + value, std::string(key) + " is not " + value});
    body();
    refusing_.pop_back();
  }

  void do_one_of(const char*, const std::function<void()>& body) override {
    std::vector<std::string> keys;
    collecting_ = &keys;
    body();
    collecting_ = nullptr;
    const Node& n = cur();
    std::size_t given = 0;
    for (const auto& k : keys) given += n.has(k) ? 1 : 0;
    if (given != 1 && !keys.empty()) {
      std::string exp = "exactly one of ";
      for (std::size_t i = 0; i < keys.size(); ++i) exp += (i ? " or " : "") + keys[i];
      n.fail(keys.front(), exp, given ? "both" : "neither");
      for (const auto& k : keys) n.ignore(k);
      return;
    }
    ++in_one_of_;
    body();
    --in_one_of_;
  }

 private:
  const Node& cur() const { return nodes_.back(); }

  // An integer written in decimal or 0x hex (a register address); true when read.
  bool read_hex(const char* key, Range r, std::int64_t& x) {
    const Node& n = cur();
    if (!n.has(key)) return false;
    const std::size_t before = n.issue_count();
    const std::string s = n.text(key, "");
    if (n.issue_count() != before) return false;
    const std::string expected = range_desc("integer", r, "") + " (decimal or 0x hex)";
    long long v = 0;
    std::size_t used = 0;
    try {
      v = std::stoll(s, &used, 0);
    } catch (const std::exception&) {
      used = 0;
    }
    if (s.empty() || used != s.size()) {
      n.fail(key, expected, "'" + s + "'");
      return false;
    }
    if (!r.contains(static_cast<double>(v))) {
      n.fail(key, expected, s);
      return false;
    }
    x = v;
    return true;
  }

  bool required(const Opt& o) const { return o.required && in_one_of_ == 0; }

  // True when the declaration must not be read: collected for one_of, an absent
  // alternative of one_of, or a key given although its `when` does not hold.
  bool skip(const char* key) {
    if (collecting_) {
      collecting_->push_back(key);
      return true;
    }
    const Node& n = cur();
    if (in_one_of_ > 0 && !n.has(key)) return true;
    if (refusing_.empty()) return false;
    if (n.has(key)) {
      n.fail(key, std::string("no ") + key + " unless " + refusing_.back().first,
             std::string(key) + " given while " + refusing_.back().second);
      n.ignore(key);
    }
    return true;
  }

  // Reads numbers into y (unit inside); false when absent or refused.
  bool read_numbers(const char* key, const Eigen::VectorXd& def, Size sz, Range r, const Unit& u, const Opt& o,
                    Eigen::VectorXd& y) {
    const Node& n = cur();
    const std::size_t before = n.issue_count();
    std::vector<double> d(static_cast<std::size_t>(def.size()));
    for (Eigen::Index i = 0; i < def.size(); ++i) d[static_cast<std::size_t>(i)] = def[i] / u.scale;
    const std::vector<double> v =
        required(o) ? n.numbers(key, sz.min, sz.max, r, said(u)) : n.numbers(key, d, sz.min, sz.max, r, said(u));
    if (!n.has(key) || n.issue_count() != before) return false;
    y.resize(static_cast<Eigen::Index>(v.size()));
    for (std::size_t i = 0; i < v.size(); ++i) y[static_cast<Eigen::Index>(i)] = v[i] * u.scale;
    return true;
  }

  std::vector<Node> nodes_;
  std::vector<std::pair<std::string, std::string>> refusing_;  // "KEY is VALUE", "KEY is not VALUE"
  std::vector<std::string>* collecting_ = nullptr;
  int in_one_of_ = 0;
};

// ================================================================= Checker

class Checker final : public Visitor {
 public:
  explicit Checker(std::string prefix) { path_.push_back(std::move(prefix)); }
  std::vector<Issue> issues;

 protected:
  void do_number(const char* key, double& x, Range r, const Unit& u, const char*, const Opt& o) override {
    if (o.inf_ideal && x == std::numeric_limits<double>::infinity() && r.contains(x)) return;
    number(key, x, r, u);
  }

  void do_optional_number(const char* key, std::optional<double>& x, Range r, const Unit& u, const char*) override {
    if (x) number(key, *x, r, u);
  }

  void do_integer(const char* key, std::int64_t& x, Range r, const char*, const Opt&) override {
    if (!r.contains(static_cast<double>(x))) fail(key, range_desc("integer", r, ""), std::to_string(x));
  }

  void do_optional_integer(const char* key, std::optional<std::int64_t>& x, Range r, const char* meaning,
                           const Opt& o) override {
    if (x) do_integer(key, *x, r, meaning, o);
  }

  void do_boolean(const char*, bool&, const char*) override {}
  void do_text(const char*, std::string&, const char*, const Opt&) override {}
  void do_texts(const char*, std::vector<std::string>&, const char*) override {}

  void do_choice(const char* key, std::size_t& index, const std::vector<std::string>& names, const char*,
                 const Opt&, bool* present) override {
    if (present && !*present) return;
    if (index >= names.size()) fail(key, choice_desc(names), "a value outside the table");
  }

  void do_vector(const char* key, Eigen::VectorXd& x, Size sz, Range r, const Unit& u, const char*,
                 const Opt& o) override {
    const auto size = static_cast<std::size_t>(x.size());
    if (sz.empty_ok && size == 0) return;
    if (size < sz.min || size > sz.max) {
      fail(key, vector_expected(sz, r, u), plural(size, "number"));
      return;
    }
    for (Eigen::Index i = 0; i < x.size(); ++i) number(key, x[i], r, u, i);
    if (o.unit_norm > 0.0 && x.allFinite() && std::abs(x.norm() - 1.0) > o.unit_norm)
      fail(key, unit_expected(x.size(), o.unit_norm), "norm " + fmt(x.norm()));
  }

  void do_vector_into(const char*, Size, Range, const Unit&, const char*,
                      const std::function<void(const Eigen::VectorXd&)>&) override {}

  void do_interval(const char* key, double& lo, double& hi, Range r, const Unit& u, const char*) override {
    const std::size_t before = issues.size();
    number(key, lo, r, u, 0);
    number(key, hi, r, u, 1);
    if (issues.size() == before && !(lo < hi))
      fail(key, "[min, max] with min < max", "[" + fmt(lo / u.scale) + ", " + fmt(hi / u.scale) + "]");
  }

  void do_inertia(const char* key, Eigen::Matrix3d& J, Range r, const Unit& u, const char*) override {
    const Range rs = scaled(r, u.scale);
    for (Eigen::Index i = 0; i < 9; ++i) {
      const double v = J(i / 3, i % 3);
      if (!std::isfinite(v) || !rs.contains(v)) {
        fail(key, range_desc("3 (diagonal) or 9 (row-major) numbers", r, said(u)),
             vec_text(Eigen::Map<const Eigen::Matrix<double, 9, 1>>(J.transpose().eval().data()), u.scale) +
                 " (row-major)");
        return;
      }
    }
  }

  void do_section(const char* key, const char*, bool required, bool*, const std::function<void()>& body) override {
    // A switched-off section (plant.sensors absent) is checked too: its values are
    // what it would run with.
    path_.push_back(join(path_.back(), key));
    optional_ += required ? 0 : 1;
    body();
    optional_ -= required ? 0 : 1;
    path_.pop_back();
  }

  void do_list(const char* key, const char*, Size sz, std::size_t& count, const std::function<void(std::size_t)>&,
               const std::function<void(std::size_t)>& element) override {
    const std::string p = join(path_.back(), key);
    // No entries inside an optional section: the section is absent (no expect: no figures).
    const bool absent = count == 0 && (sz.min == 0 || sz.empty_ok || optional_ > 0);
    if (!absent && (count < sz.min || count > sz.max))
      fail(key, size_desc(sz.min, sz.max, "mapping"), plural(count, "mapping"));
    for (std::size_t i = 0; i < count; ++i) {
      path_.push_back(p + "[" + std::to_string(i) + "]");
      element(i);
      path_.pop_back();
    }
  }

  void do_when(bool active, const char*, const char*, const std::function<void()>& body) override {
    if (active) body();  // keys that do not apply are not used, so not checked
  }

  void do_one_of(const char*, const std::function<void()>& body) override { body(); }

 private:
  void fail(const std::string& key, const std::string& expected, const std::string& found) {
    issues.push_back(Issue{"", join(path_.back(), key), expected, found});
  }

  // One number; `element` >= 0 names it as KEY[i] (as the reader does).
  void number(const std::string& key, double x, Range r, const Unit& u, Eigen::Index element = -1) {
    if (std::isfinite(x) && scaled(r, u.scale).contains(x)) return;
    const std::string k = element < 0 ? key : key + "[" + std::to_string(element) + "]";
    fail(k, (std::isfinite(x) ? "" : "finite ") + range_desc("number", r, said(u)), fmt(x / u.scale));
  }

  std::vector<std::string> path_;
  int optional_ = 0;  // depth of optional sections around the current declaration
};

// ================================================================= Describer

class Describer final : public Visitor {
 public:
  explicit Describer(std::string prefix) { path_.push_back(std::move(prefix)); }
  std::vector<Row> rows;

 protected:
  void do_number(const char* key, double& x, Range r, const Unit& u, const char* meaning, const Opt& o) override {
    Row& w = add(key, Row::Kind::kNumber, meaning, u, r.str().empty() ? "any" : r.str(), o);
    w.value_yaml = fmt(x / u.scale);
    w.raw = {x};
    w.bounds = r;
    if (w.shown_default.empty()) w.shown_default = w.value_yaml;
  }

  void do_optional_number(const char* key, std::optional<double>& x, Range r, const Unit& u,
                          const char* meaning) override {
    Row& w = add(key, Row::Kind::kNumber, meaning, u, r.str().empty() ? "any" : r.str(), Opt{});
    w.bounds = r;
    if (x) {
      w.value_yaml = fmt(*x / u.scale);
      w.raw = {*x};
    }
    w.shown_default = x ? w.value_yaml : "none";
  }

  void do_integer(const char* key, std::int64_t& x, Range r, const char* meaning, const Opt& o) override {
    // Integer bounds in full ("9007199254740992", not "9.00719925474e+15").
    const auto whole = [](double b) { return std::to_string(static_cast<long long>(b)); };
    std::string range = "any";
    if (std::isfinite(r.min) && std::isfinite(r.max)) range = "[" + whole(r.min) + ", " + whole(r.max) + "]";
    else if (!r.str().empty()) range = r.str();
    if (o.hex) range += ", decimal or 0x hex";
    Row& w = add(key, Row::Kind::kInteger, meaning, Unit(), range, o);
    w.value_yaml = o.hex && x >= 0 ? hex(x) : std::to_string(x);
    w.raw = {static_cast<double>(x)};
    w.bounds = r;
    if (w.shown_default.empty()) w.shown_default = w.value_yaml;
  }

  void do_optional_integer(const char* key, std::optional<std::int64_t>& x, Range r, const char* meaning,
                           const Opt& o) override {
    std::int64_t y = x.value_or(0);
    do_integer(key, y, r, meaning, o);
    Row& w = rows.back();
    if (!x) {
      w.value_yaml.clear();
      w.raw.clear();
      if (!o.shown) w.shown_default = "none";
    }
  }

  void do_boolean(const char* key, bool& x, const char* meaning) override {
    Row& w = add(key, Row::Kind::kBoolean, meaning, Unit(), "true \\| false", Opt{});
    w.value_yaml = x ? "true" : "false";
    w.raw = {x ? 1.0 : 0.0};
    w.shown_default = w.value_yaml;
  }

  void do_text(const char* key, std::string& x, const char* meaning, const Opt& o) override {
    Row& w = add(key, Row::Kind::kText, meaning, Unit(), "a string", o);
    w.value_yaml = yaml_quote(x);
    if (w.shown_default.empty()) w.shown_default = x.empty() ? "empty" : "`" + x + "`";
  }

  void do_texts(const char* key, std::vector<std::string>& x, const char* meaning) override {
    Row& w = add(key, Row::Kind::kTexts, meaning, Unit(), "a list of strings", Opt{});
    w.value_yaml = "[";
    for (std::size_t i = 0; i < x.size(); ++i) w.value_yaml += (i ? ", " : "") + yaml_quote(x[i]);
    w.value_yaml += "]";
    w.shown_default = x.empty() ? "[]" : w.value_yaml;
  }

  void do_choice(const char* key, std::size_t& index, const std::vector<std::string>& names, const char* meaning,
                 const Opt& o, bool* present) override {
    std::string range;
    for (std::size_t i = 0; i < names.size(); ++i) range += (i ? " \\| " : "") + names[i];
    Row& w = add(key, Row::Kind::kChoice, meaning, Unit(), range, o);
    w.choices = names;
    const bool none = present && !*present;
    if (!none && index < names.size()) {
      w.value_yaml = names[index];
      w.raw = {static_cast<double>(index)};
    }
    if (w.shown_default.empty()) w.shown_default = none ? "none" : "`" + w.value_yaml + "`";
  }

  void do_vector(const char* key, Eigen::VectorXd& x, Size n, Range r, const Unit& u, const char* meaning,
                 const Opt& o) override {
    std::string range = size_text(n, "number");
    if (!r.str().empty()) range += " in " + r.str();
    if (o.unit_norm > 0.0) range += ", norm 1";
    Row& w = add(key, Row::Kind::kVector, meaning, u, range, o);
    w.value_yaml = vec_text(x, u.scale);
    w.raw.assign(x.data(), x.data() + x.size());
    w.bounds = r;
    w.size = n;
    if (w.shown_default.empty()) w.shown_default = x.size() == 0 ? "none" : w.value_yaml;
  }

  void do_vector_into(const char* key, Size n, Range r, const Unit& u, const char* meaning,
                      const std::function<void(const Eigen::VectorXd&)>&) override {
    std::string range = size_text(n, "number");
    if (!r.str().empty()) range += " in " + r.str();
    Row& w = add(key, Row::Kind::kVector, meaning, u, range, Opt{});
    w.bounds = r;
    w.size = n;
    w.shown_default = "none";
  }

  void do_interval(const char* key, double& lo, double& hi, Range r, const Unit& u, const char* meaning) override {
    Row& w = add(key, Row::Kind::kInterval, meaning, u, "[min, max] in " + r.str() + ", min < max", Opt{});
    w.value_yaml = "[" + fmt(lo / u.scale) + ", " + fmt(hi / u.scale) + "]";
    w.raw = {lo, hi};
    w.bounds = r;
    w.size = Size::exactly(2);
    w.shown_default = w.value_yaml;
  }

  void do_inertia(const char* key, Eigen::Matrix3d& J, Range r, const Unit& u, const char* meaning) override {
    Row& w = add(key, Row::Kind::kInertia, meaning, u, "3 (diagonal) or 9 (row-major) numbers in " + r.str(), Opt{});
    const bool diagonal = Eigen::Matrix3d(J.diagonal().asDiagonal()) == J;
    if (diagonal) {
      w.value_yaml = vec_text(J.diagonal(), u.scale);
    } else {
      const Eigen::Matrix3d t = J.transpose();
      w.value_yaml = vec_text(Eigen::Map<const Eigen::Matrix<double, 9, 1>>(t.data()), u.scale);
    }
    const Eigen::Matrix3d t = J.transpose();
    w.raw.assign(t.data(), t.data() + 9);
    w.bounds = r;
    w.shown_default = diagonal ? "diag " + w.value_yaml : w.value_yaml;
  }

  void do_section(const char* key, const char* meaning, bool required, bool* present,
                  const std::function<void()>& body) override {
    // Root sections caption their table; a sub-section whose presence switches a
    // feature on gets a row of its own.
    if (path_.size() == 1 || present) {
      Row& w = add(key, Row::Kind::kSection, meaning, Unit(), "a mapping", Opt{});
      w.required = required;
      w.shown_default = required ? "required" : "none";
    }
    path_.push_back(join(path_.back(), key));
    body();
    path_.pop_back();
  }

  void do_list(const char* key, const char* meaning, Size n, std::size_t& count, const std::function<void(std::size_t)>&,
               const std::function<void(std::size_t)>& element) override {
    const std::string range = size_text(n, "mapping");
    Row& w = add(key, Row::Kind::kList, meaning, Unit(), n.empty_ok ? "none or " + range : range, Opt{});
    w.required = n.min > 0 && !n.empty_ok;
    w.size = n;
    w.shown_default = w.required ? "required" : "none";
    path_.push_back(join(path_.back(), key) + "[]");
    element(count);  // the prototype entry
    path_.pop_back();
  }

  void do_when(bool, const char* key, const char* value, const std::function<void()>& body) override {
    conditions_.push_back({join(path_.back(), key), value});
    body();
    conditions_.pop_back();
  }

  void do_one_of(const char*, const std::function<void()>& body) override {
    const std::size_t first = rows.size();
    ++one_of_;
    body();
    --one_of_;
    std::string keys;
    for (std::size_t i = first; i < rows.size(); ++i) {
      const std::string& p = rows[i].path;
      keys += (keys.empty() ? "" : " | ") + p.substr(p.rfind('.') + 1);
    }
    for (std::size_t i = first; i < rows.size(); ++i) {
      rows[i].one_of = keys;
      rows[i].shown_default = "required (one of)";
    }
  }

 private:
  Row& add(const char* key, Row::Kind kind, const char* meaning, const Unit& u, const std::string& range,
           const Opt& o) {
    Row w;
    w.path = join(path_.back(), key);
    w.kind = kind;
    w.meaning = meaning;
    w.unit = u.name;
    w.range = range;
    w.required = o.required && one_of_ == 0;
    if (o.shown) w.shown_default = o.shown;
    else if (w.required) w.shown_default = "required";
    if (!conditions_.empty()) {
      const auto& [k, value] = conditions_.back();
      w.condition = k.substr(k.rfind('.') + 1) + ": " + value;
      w.condition_key = k;
      w.condition_value = value;
    }
    rows.push_back(w);
    return rows.back();
  }

  std::vector<std::string> path_;
  std::vector<std::pair<std::string, std::string>> conditions_;  // full key, value
  int one_of_ = 0;
};

std::string cell(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '|' && (o.empty() || o.back() != '\\')) o += "\\|";
    else o += c;
  }
  return o;
}

}  // namespace

// ================================================================= entry points

namespace detail {

void run_reader(const Node& node, const std::function<void(Visitor&)>& visit) {
  Reader r(node);
  visit(r);
}

std::vector<Issue> run_checker(const std::string& prefix, const std::function<void(Visitor&)>& visit) {
  Checker c(prefix);
  visit(c);
  return c.issues;
}

std::vector<Row> run_describer(const std::string& prefix, const std::function<void(Visitor&)>& visit) {
  Describer d(prefix);
  visit(d);
  return d.rows;
}

}  // namespace detail

void Visitor::choice(const char* key, std::string& x, const std::vector<std::string>& allowed, const char* meaning,
                     const Opt& o) {
  std::size_t i = allowed.size();
  for (std::size_t k = 0; k < allowed.size(); ++k)
    if (allowed[k] == x) i = k;
  do_choice(key, i, allowed, meaning, o, nullptr);
  if (i < allowed.size()) x = allowed[i];
}

void record(const Node& node, const std::vector<Issue>& issues) {
  // A value the reader refused kept its default; checking that default would only
  // restate the reader's issue in other words, so the reader's stands alone.
  std::vector<Issue> fresh;
  for (const auto& i : issues)
    if (!node.reported(i.key)) fresh.push_back(i);
  for (const auto& i : fresh) node.fail(i.key, i.expected, i.found);
}

std::string markdown_table(const std::vector<Row>& rows, const std::string& section) {
  std::ostringstream o;
  const std::string prefix = section + ".";
  for (const auto& r : rows)
    if (r.path == section && r.kind == Row::Kind::kSection)
      o << "`" << section << "`" << (r.required ? "" : " (optional)") << ": " << r.meaning << ".\n\n";
  o << "| key | default | range or choices | unit | meaning |\n|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    if (r.path.compare(0, prefix.size(), prefix) != 0) continue;
    std::string meaning = r.meaning;
    if (!r.condition.empty()) meaning += " (only with `" + r.condition + "`)";
    if (!r.one_of.empty()) meaning += " (exactly one of `" + r.one_of + "`)";
    o << "| `" << r.path.substr(prefix.size()) << "` | " << cell(r.shown_default) << " | " << cell(r.range) << " | "
      << cell(r.unit) << " | " << cell(meaning) << " |\n";
  }
  return o.str();
}

}  // namespace hil::config
