// Strict YAML configuration reading.
//
// A Document loads one YAML file. Components read their keys through Node
// accessors that check type and range; every problem is recorded as an Issue
// (file, key path, expected, found) instead of throwing, so a user sees ALL the
// problems of a file at once. Keys present in the file but never read are
// reported as unknown by Document::finish(). finish() throws ConfigError when
// any issue was recorded.
//
//   auto doc = hil::config::Document::load("scenarios/gcmg_roll90.yaml");
//   auto plant = doc.root().child("plant");
//   double dt = plant.number("dt_s", 0.01, {1e-6, 1.0}, "s");
//   doc.ignore_sections({"controller", "gateway"});  // other processes' keys
//   doc.finish();  // throws ConfigError listing every issue
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <initializer_list>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace YAML {
class Node;
}

namespace hil::config {

/// One problem in a configuration file.
struct Issue {
  std::string file;      ///< path of the YAML file
  std::string key;       ///< dotted key path, e.g. "controller.gains.kp" or "gateway.drives[2].sign"
  std::string expected;  ///< what was expected, e.g. "number in [0, 10] s"
  std::string found;     ///< what was found, e.g. "-3", "missing", "a sequence", "unknown key"
  /// "FILE: KEY: expected EXPECTED, found FOUND" ("FILE: expected ..." when key
  /// is empty, for problems of the whole file).
  std::string str() const;
};

/// Thrown by Document::finish() (and Document::load() for unreadable/unparsable files).
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(std::vector<Issue> issues);
  const std::vector<Issue>& issues() const { return issues_; }

 private:
  std::vector<Issue> issues_;
};

/// Closed numeric range [min, max]; either side may be infinite.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};

class Document;
struct DocState;  // shared by a Document and all its Nodes (defined in config.cpp)

/// A view on one YAML mapping (or the root) that records what was read.
/// Cheap to copy. All accessors are const and never throw; on a problem they
/// record an Issue and return the default (or 0 / empty for required keys;
/// required sequences return size_min zeros so indexing stays safe).
/// A node whose own absence or wrong type was already reported (a failed
/// child()) records no further "missing" issues for the keys below it.
class Node {
 public:
  /// Dotted path of this node ("" for the root).
  const std::string& path() const { return path_; }
  /// True if the key exists (marks nothing as read).
  bool has(const std::string& key) const;
  /// True if this node exists in the file.
  bool present() const;

  // --- scalars. `unit` is only used in messages ("number in [0, 1] s").
  double number(const std::string& key, Range r = {}, const std::string& unit = "") const;  // required
  double number(const std::string& key, double def, Range r = {}, const std::string& unit = "") const;
  std::int64_t integer(const std::string& key, Range r = {}) const;  // required
  std::int64_t integer(const std::string& key, std::int64_t def, Range r = {}) const;
  bool boolean(const std::string& key) const;  // required
  bool boolean(const std::string& key, bool def) const;
  std::string text(const std::string& key) const;  // required
  std::string text(const std::string& key, const std::string& def) const;
  /// A string that must be one of `allowed` ("expected one of sim | modbus, found 'simm'").
  /// On a problem the required form returns allowed.front(), so callers stay on a valid branch.
  std::string choice(const std::string& key, const std::vector<std::string>& allowed) const;
  std::string choice(const std::string& key, const std::string& def,
                     const std::vector<std::string>& allowed) const;

  // --- sequences of numbers. size_min/size_max bound the length (inclusive).
  std::vector<double> numbers(const std::string& key, std::size_t size_min, std::size_t size_max,
                              Range r = {}, const std::string& unit = "") const;  // required
  std::vector<double> numbers(const std::string& key, const std::vector<double>& def,
                              std::size_t size_min, std::size_t size_max, Range r = {},
                              const std::string& unit = "") const;
  /// Fixed-size vector, e.g. vector("omega0_deg_s", 3).
  Eigen::VectorXd vector(const std::string& key, std::size_t size, Range r = {},
                         const std::string& unit = "") const;  // required
  Eigen::VectorXd vector(const std::string& key, const Eigen::VectorXd& def, Range r = {},
                         const std::string& unit = "") const;
  std::vector<std::string> texts(const std::string& key,
                                 const std::vector<std::string>& def) const;

  // --- structure
  /// Required mapping child; records "expected a mapping, found missing" if absent.
  Node child(const std::string& key) const;
  /// Optional mapping child: a node that is not present() when missing; reading
  /// keys with defaults from it gives the defaults and records nothing.
  Node optional_child(const std::string& key) const;
  /// Elements of a required sequence of mappings (size bounds as for numbers).
  /// Always returns between size_min and size_max nodes; fillers for missing
  /// elements are absent nodes that report nothing.
  std::vector<Node> list(const std::string& key, std::size_t size_min, std::size_t size_max) const;

  /// Record a problem found by the component itself (cross-field checks), e.g.
  /// node.fail("gimbals", "4 gimbal axes", "3").
  void fail(const std::string& key, const std::string& expected, const std::string& found) const;

  /// Mark every key below this node as read (a section owned by someone else).
  void ignore(const std::string& key) const;

 private:
  friend class Document;
  Node(std::shared_ptr<DocState> doc, std::shared_ptr<YAML::Node> node, std::string path);
  std::shared_ptr<DocState> doc_;
  std::shared_ptr<YAML::Node> node_;  // null when absent
  std::string path_;
  bool quiet_ = false;  // absence already reported: required reads below stay silent
};

/// One loaded YAML file.
class Document {
 public:
  /// Reads and parses the file. Throws ConfigError if it cannot be read or parsed
  /// (the issue names the file, line and column).
  static Document load(const std::string& file);
  /// Parses YAML text; `name` stands in for the file name in messages (tests).
  static Document parse(const std::string& text, const std::string& name = "<string>");

  Node root() const;
  const std::string& file() const;

  /// Top-level sections read by other processes: marked read, not reported unknown.
  void ignore_sections(std::initializer_list<std::string> sections) const;

  /// Issues recorded so far plus unknown keys (present but never read).
  std::vector<Issue> issues() const;
  /// Throws ConfigError if issues() is not empty.
  void finish() const;

 private:
  explicit Document(std::shared_ptr<DocState> s) : state_(std::move(s)) {}
  std::shared_ptr<DocState> state_;
};

}  // namespace hil::config
