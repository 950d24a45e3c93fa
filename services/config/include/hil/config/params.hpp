// Parameters declared once, in the manner of Drake's Serialize/Visit.
//
// A params struct keeps its defaults in its member initializers. One function per
// struct declares every field once: its YAML key, range, unit (with the factor from
// the key's unit to the unit inside) and a one-line meaning:
//
//   void visit(hil::config::Visitor& v, ControllerParams& p) {
//     v.section("controller", "attitude law and steering, read by the controller", [&] {
//       v.number("kp", p.kp, {0, 1e6}, "N m", "attitude gain K_p (P1 Table 1)");
//       v.number("gimbal_rate_max_deg_s", p.gimbal_rate_max, {1e-9, 1e5}, units::deg_s,
//                "delta_dot_th of P1 eq. 87: one common factor on the gimbal rates");
//       v.when(p.torque_law == TorqueLaw::kConstant, "torque_law", "constant", [&] {
//         v.vector("constant_torque_Nm", p.constant_torque_B, Size::exactly(3), {-1e6, 1e6}, "N m",
//                  "L_r, body frame", Opt::req());
//       });
//     });
//   }
//
// Three visitors walk the same declarations:
//   read(node, visit, p)  a YAML file -> the struct; every problem is recorded on the
//                         document (file, key, expected, found), defaults where absent
//   check(visit, p)       a struct built in code -> issues (file empty, the YAML key)
//   describe(visit, p)    one Row per key: the README key tables and the tests
// Cross-field rules stay code, in one check function per struct that the loader runs
// on what it read and the constructor runs on what it is given, so a file and a
// struct built in code get the same issues. A constructor refuses with
// config::refuse("GcmgPlant", issues) (ConfigError, "expected ..., got ... (key)").
//
// A loader:     P p; config::read(root, visit, p); config::record(root, check(p));
// A new key:    one declaration in visit(); then build/bin/hil-params --update README.md
#pragma once

#include "hil/config/config.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace hil::config {

/// The unit a key is written in, and the factor to the unit inside:
/// value inside = value in the file * scale ("deg/s" with scale pi/180: rad/s inside).
struct Unit {
  const char* name = "";
  double scale = 1.0;
  Unit() = default;
  Unit(const char* n, double s = 1.0) : name(n), scale(s) {}  // NOLINT: "N m" reads as a unit
};

namespace units {
constexpr double kDeg = 3.14159265358979323846 / 180.0;  ///< rad per degree (hil::att::kDeg)
inline const Unit deg{"deg", kDeg};
inline const Unit deg_s{"deg/s", kDeg};
inline const Unit deg_s2{"deg/s^2", kDeg};
}  // namespace units

/// One name of an enum's YAML table.
template <class E>
struct Named {
  E value;
  const char* name;
};

/// The one name table of an enum, used for loading, messages, docs and `*_name()`.
template <class E>
class Names {
 public:
  template <std::size_t N>
  constexpr Names(const Named<E> (&table)[N]) : data_(table), size_(N) {}  // NOLINT: from the table
  /// The YAML name of `e` ("?" if the table lacks it).
  const char* name(E e) const {
    for (std::size_t i = 0; i < size_; ++i)
      if (data_[i].value == e) return data_[i].name;
    return "?";
  }
  /// The value named `s`, if any.
  std::optional<E> value(const std::string& s) const {
    for (std::size_t i = 0; i < size_; ++i)
      if (s == data_[i].name) return data_[i].value;
    return std::nullopt;
  }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (std::size_t i = 0; i < size_; ++i) out.emplace_back(data_[i].name);
    return out;
  }
  std::size_t size() const { return size_; }
  const Named<E>& operator[](std::size_t i) const { return data_[i]; }

 private:
  const Named<E>* data_;
  std::size_t size_;
};

/// How many numbers (or list entries) a key holds. `dim` names a size that depends
/// on other keys ("N": cluster.count) in the tables.
struct Size {
  std::size_t min = 0;
  std::size_t max = 0;
  const char* dim = nullptr;
  bool empty_ok = false;  ///< absent/empty allowed besides [min, max] (an empty vector: "none")
  static Size exactly(std::size_t n) { return {n, n, nullptr, false}; }
  static Size between(std::size_t lo, std::size_t hi) { return {lo, hi, nullptr, false}; }
  /// n entries, shown as `dim` ("N", "N+1").
  static Size named(std::size_t n, const char* dim) { return {n, n, dim, false}; }
  Size or_empty() const {
    Size s = *this;
    s.empty_ok = true;
    return s;
  }
};

/// Rarely needed options of one declaration.
struct Opt {
  bool required = false;       ///< the file must give the key (the code default is for code)
  const char* shown = nullptr; ///< the default in words for the tables ("N zeros", "dt_s")
  double unit_norm = 0.0;      ///< vectors: norm 1 within this; a file's value is normalised
  bool hex = false;            ///< integers: a file may write 0x hex too (register addresses)
  bool inf_ideal = false;      ///< numbers: +inf (ideal) accepted from code; a file gives finite ones
  static Opt req() { return Opt{true, nullptr, 0.0}; }
  static Opt shown_as(const char* s) { return Opt{false, s, 0.0}; }
  static Opt unit_vector(double tol) { return Opt{false, nullptr, tol}; }
  static Opt hex_or_decimal() { return Opt{false, nullptr, 0.0, true}; }
  static Opt infinite_is_ideal() { return Opt{false, nullptr, 0.0, false, true}; }
};

/// One declared key, as the tables and the tests see it.
struct Row {
  enum class Kind { kNumber, kInteger, kBoolean, kText, kTexts, kChoice, kVector, kInterval, kInertia, kList, kSection };
  std::string path;           ///< full dotted key, list entries as "[]": "controller.targets[].t_s"
  Kind kind = Kind::kNumber;
  std::string meaning;
  std::string unit;           ///< as written in the key's unit ("deg/s"); "" when none
  std::string range;          ///< "[0, 1e+06]", "a | b", "3 numbers in [-1, 1]"
  std::string shown_default;  ///< the default as the tables print it ("required", "0", "[0, 0, 0]")
  bool required = false;
  std::string condition;      ///< "torque_law: constant" for keys that apply only then
  std::string condition_key;  ///< the full key of the condition ("controller.torque_law")
  std::string condition_value;  ///< its value ("constant")
  std::string one_of;         ///< set for alternatives: "euler321_deg | q"
  // For generated tests: the current value as YAML (in the key's unit), the same
  // value inside (raw, exact), and bounds to leave.
  std::string value_yaml;
  std::vector<double> raw;
  Range bounds;
  Size size;
  std::vector<std::string> choices;
};

/// What every visitor does with a declaration. Struct visit functions call the
/// public members; the three visitors implement the protected ones.
class Visitor {
 public:
  virtual ~Visitor() = default;

  // ----------------------------------------------------------------- scalars
  void number(const char* key, double& x, Range r, const Unit& u, const char* meaning, const Opt& o = {}) {
    do_number(key, x, r, u, meaning, o);
  }
  /// A number that may be absent (std::nullopt: no default).
  void number(const char* key, std::optional<double>& x, Range r, const Unit& u, const char* meaning) {
    do_optional_number(key, x, r, u, meaning);
  }
  template <class T, class = std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>>>
  void integer(const char* key, T& x, Range r, const char* meaning, const Opt& o = {}) {
    std::int64_t y = static_cast<std::int64_t>(x);
    do_integer(key, y, r, meaning, o);
    x = static_cast<T>(y);
  }
  /// An integer that may be absent (std::nullopt: none given, e.g. "the drive's own index").
  template <class T, class = std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>>>
  void integer(const char* key, std::optional<T>& x, Range r, const char* meaning, const Opt& o = {}) {
    std::optional<std::int64_t> y;
    if (x) y = static_cast<std::int64_t>(*x);
    do_optional_integer(key, y, r, meaning, o);
    x = y ? std::optional<T>(static_cast<T>(*y)) : std::nullopt;
  }
  void boolean(const char* key, bool& x, const char* meaning) { do_boolean(key, x, meaning); }
  void text(const char* key, std::string& x, const char* meaning, const Opt& o = {}) {
    do_text(key, x, meaning, o);
  }
  void texts(const char* key, std::vector<std::string>& x, const char* meaning) { do_texts(key, x, meaning); }

  /// An enum by its name table.
  /// (A value missing from the table, say a cast integer, has index names.size().)
  template <class E>
  void choice(const char* key, E& x, const Names<E>& names, const char* meaning, const Opt& o = {}) {
    std::size_t i = index_of(names, x);
    do_choice(key, i, names.names(), meaning, o, nullptr);
    if (i < names.size()) x = names[i].value;
  }
  /// An enum that may be absent (`present` false: none chosen).
  template <class E>
  void choice(const char* key, bool& present, E& x, const Names<E>& names, const char* meaning) {
    std::size_t i = index_of(names, x);
    do_choice(key, i, names.names(), meaning, {}, &present);
    if (i < names.size()) x = names[i].value;
  }
  /// A string that must be one of `allowed`.
  void choice(const char* key, std::string& x, const std::vector<std::string>& allowed, const char* meaning,
              const Opt& o = {});

  // ----------------------------------------------------------------- vectors
  /// Numbers in a fixed-size Eigen vector or an Eigen::VectorXd (any size in `n`).
  template <class Derived>
  void vector(const char* key, Eigen::PlainObjectBase<Derived>& x, Size n, Range r, const Unit& u,
              const char* meaning, const Opt& o = {}) {
    Eigen::VectorXd y = x;
    do_vector(key, y, n, r, u, meaning, o);
    if constexpr (Derived::SizeAtCompileTime == Eigen::Dynamic) {
      x = y;
    } else {
      if (y.size() == x.size()) x = y;
    }
  }
  /// Numbers stored in another form: `store` receives them (in the unit inside) when
  /// the file gives the key. Only checked where they are stored (an alternative form
  /// inside one_of, e.g. euler321_deg of a target kept as its quaternion).
  void vector_into(const char* key, Size n, Range r, const Unit& u, const char* meaning,
                   const std::function<void(const Eigen::VectorXd&)>& store) {
    do_vector_into(key, n, r, u, meaning, store);
  }
  /// [min, max] as two numbers with min < max, stored in two fields.
  void interval(const char* key, double& lo, double& hi, Range r, const Unit& u, const char* meaning) {
    do_interval(key, lo, hi, r, u, meaning);
  }
  /// A 3x3 inertia as 3 (diagonal) or 9 (row-major) numbers.
  void inertia(const char* key, Eigen::Matrix3d& J, Range r, const Unit& u, const char* meaning) {
    do_inertia(key, J, r, u, meaning);
  }

  // ----------------------------------------------------------------- structure
  /// A mapping the file must have; the body declares its keys.
  void section(const char* key, const char* meaning, const std::function<void()>& body) {
    do_section(key, meaning, true, nullptr, body);
  }
  /// A mapping that may be absent (its keys keep their defaults); `present`, when
  /// given, records whether it was there (a section whose presence switches a feature on).
  void optional_section(const char* key, const char* meaning, const std::function<void()>& body,
                        bool* present = nullptr) {
    do_section(key, meaning, false, present, body);
  }
  /// A sequence of mappings, one struct each (n.min > 0: the file must have it, unless
  /// n.or_empty(): absent, or n.min to n.max entries).
  template <class T>
  void list(const char* key, std::vector<T>& items, Size n, const char* meaning,
            const std::function<void(T&)>& element) {
    T prototype{};
    std::size_t count = items.size();
    do_list(
        key, meaning, n, count, [&](std::size_t k) { items.resize(k); },
        [&](std::size_t i) { element(i < items.size() ? items[i] : prototype); });
  }
  /// The same over storage that is not a vector of structs: `resize(k)` makes room
  /// for k entries, `element(i)` declares entry i (i may be the prototype index, count).
  void list(const char* key, const char* meaning, Size n, std::size_t& count,
            const std::function<void(std::size_t)>& resize, const std::function<void(std::size_t)>& element) {
    do_list(key, meaning, n, count, resize, element);
  }
  /// Keys that apply only while `key` (of the same section) is `value`: read when
  /// `active`, refused when given otherwise; checked and described always.
  void when(bool active, const char* key, const char* value, const std::function<void()>& body) {
    do_when(active, key, value, body);
  }
  /// Exactly one of the keys the body declares must be given (e.g. q | euler321_deg).
  void one_of(const char* meaning, const std::function<void()>& body) { do_one_of(meaning, body); }

 protected:
  virtual void do_number(const char* key, double& x, Range r, const Unit& u, const char* meaning, const Opt& o) = 0;
  virtual void do_optional_number(const char* key, std::optional<double>& x, Range r, const Unit& u,
                                  const char* meaning) = 0;
  virtual void do_integer(const char* key, std::int64_t& x, Range r, const char* meaning, const Opt& o) = 0;
  virtual void do_optional_integer(const char* key, std::optional<std::int64_t>& x, Range r, const char* meaning,
                                   const Opt& o) = 0;
  virtual void do_boolean(const char* key, bool& x, const char* meaning) = 0;
  virtual void do_text(const char* key, std::string& x, const char* meaning, const Opt& o) = 0;
  virtual void do_texts(const char* key, std::vector<std::string>& x, const char* meaning) = 0;
  virtual void do_choice(const char* key, std::size_t& index, const std::vector<std::string>& names,
                         const char* meaning, const Opt& o, bool* present) = 0;
  virtual void do_vector(const char* key, Eigen::VectorXd& x, Size n, Range r, const Unit& u, const char* meaning,
                         const Opt& o) = 0;
  virtual void do_vector_into(const char* key, Size n, Range r, const Unit& u, const char* meaning,
                              const std::function<void(const Eigen::VectorXd&)>& store) = 0;
  virtual void do_interval(const char* key, double& lo, double& hi, Range r, const Unit& u, const char* meaning) = 0;
  virtual void do_inertia(const char* key, Eigen::Matrix3d& J, Range r, const Unit& u, const char* meaning) = 0;
  virtual void do_section(const char* key, const char* meaning, bool required, bool* present,
                          const std::function<void()>& body) = 0;
  virtual void do_list(const char* key, const char* meaning, Size n, std::size_t& count,
                       const std::function<void(std::size_t)>& resize,
                       const std::function<void(std::size_t)>& element) = 0;
  virtual void do_when(bool active, const char* key, const char* value, const std::function<void()>& body) = 0;
  virtual void do_one_of(const char* meaning, const std::function<void()>& body) = 0;

 private:
  template <class E>
  static std::size_t index_of(const Names<E>& names, E x) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i].value == x) return i;
    return names.size();
  }
};

// ------------------------------------------------------------------- the visitors

/// Reads the declared keys of `node` (the document root for a struct whose visit opens
/// its sections) into `p`; absent keys keep p's values, every problem is recorded on
/// the document. Values that fail keep p's values too, so p stays usable.
template <class P>
void read(const Node& node, void (*visit)(Visitor&, P&), P& p);
/// The problems of `p` against its declarations (file empty, keys under `prefix`).
template <class P>
std::vector<Issue> check(void (*visit)(Visitor&, P&), const P& p, const std::string& prefix = "");
/// One Row per declared key of `p` (its values are the defaults shown).
template <class P>
std::vector<Row> describe(void (*visit)(Visitor&, P&), const P& p, const std::string& prefix = "");

/// The same for declarations that need more than the struct (the gateway's, which take
/// the backend registry): `visit` declares on the visitor it is given.
void read(const Node& node, const std::function<void(Visitor&)>& visit);
std::vector<Issue> check(const std::function<void(Visitor&)>& visit, const std::string& prefix = "");
std::vector<Row> describe(const std::function<void(Visitor&)>& visit, const std::string& prefix = "");

/// Records `issues` (from a check function, keys from the root) on the document of the
/// root node `root`, with its file; an issue at a key the reader already refused (at,
/// above or below it) is left out.
void record(const Node& root, const std::vector<Issue>& issues);

/// The markdown table of `rows` whose path lies under `section` (keys shown relative
/// to it): key, default, range or choices, unit, meaning.
std::string markdown_table(const std::vector<Row>& rows, const std::string& section);

// ------------------------------------------------------------------- implementation

namespace detail {
/// Runs `visit` on a Reader/Checker/Describer (defined in params.cpp).
void run_reader(const Node& node, const std::function<void(Visitor&)>& visit);
std::vector<Issue> run_checker(const std::string& prefix, const std::function<void(Visitor&)>& visit);
std::vector<Row> run_describer(const std::string& prefix, const std::function<void(Visitor&)>& visit);
}  // namespace detail

inline void read(const Node& node, const std::function<void(Visitor&)>& visit) { detail::run_reader(node, visit); }
inline std::vector<Issue> check(const std::function<void(Visitor&)>& visit, const std::string& prefix) {
  return detail::run_checker(prefix, visit);
}
inline std::vector<Row> describe(const std::function<void(Visitor&)>& visit, const std::string& prefix) {
  return detail::run_describer(prefix, visit);
}

template <class P>
void read(const Node& node, void (*visit)(Visitor&, P&), P& p) {
  detail::run_reader(node, [&](Visitor& v) { visit(v, p); });
}

template <class P>
std::vector<Issue> check(void (*visit)(Visitor&, P&), const P& p, const std::string& prefix) {
  P copy = p;  // visit functions take the struct by reference; a check never changes it
  return detail::run_checker(prefix, [&](Visitor& v) { visit(v, copy); });
}

template <class P>
std::vector<Row> describe(void (*visit)(Visitor&, P&), const P& p, const std::string& prefix) {
  P copy = p;
  return detail::run_describer(prefix, [&](Visitor& v) { visit(v, copy); });
}

}  // namespace hil::config
