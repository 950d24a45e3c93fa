// Strict YAML configuration reading.
//
// A Document loads one YAML file. Components read their keys through Node
// accessors that check type and range; every problem is recorded as an Issue
// (file, key path, expected, found) instead of throwing, so a user sees ALL the
// problems of a file at once. Keys present in the file but never read are
// reported as unknown by Document::finish(). finish() throws ConfigError when
// any issue was recorded. Parameters are declared once with params.hpp, which
// reads them through these accessors.
//
// Input limits: a file larger than kMaxFileBytes is refused before it is read,
// and nesting deeper than kMaxDepth or a sequence (or mapping) longer than
// kMaxEntries is refused before a tree is built, each with one Issue.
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

/// A scenario is a few kilobytes; 1 MiB leaves room for long target lists and
/// refuses a runaway file (a 46 MB list once took 47 s and 5.4 GiB to refuse).
constexpr std::size_t kMaxFileBytes = 1024 * 1024;
/// The deepest scenario key is five levels down (gateway.modbus.layout.OBJECT.address).
constexpr std::size_t kMaxDepth = 32;
/// Longest sequence or mapping accepted (the controller's targets list is bounded alike).
constexpr std::size_t kMaxEntries = 100000;

/// One configuration problem: in a file (file set) or in a params struct built in
/// code (file empty; key is the YAML key the field is read from).
struct Issue {
  std::string file;      ///< path of the YAML file; empty for a struct built in code
  std::string key;       ///< dotted key path, e.g. "controller.gains.kp" or "gateway.drives[2].sign"
  std::string expected;  ///< what was expected, e.g. "number in [0, 10] s"
  std::string found;     ///< what was found, e.g. "-3", "missing", "a sequence", "unknown key"
  /// "FILE: KEY: expected EXPECTED, found FOUND" ("FILE: expected ..." when key
  /// is empty, for problems of the whole file); without a file (a struct built in
  /// code) "expected EXPECTED, got FOUND (KEY)".
  std::string str() const;
  bool operator==(const Issue& o) const {
    return file == o.file && key == o.key && expected == o.expected && found == o.found;
  }
};

/// A refused configuration: thrown by Document::finish() (and Document::load() for
/// unreadable, oversized or unparsable files), and by a core's constructor that
/// refuses its params (config::refuse()).
class ConfigError : public std::invalid_argument {
 public:
  /// "configuration refused (N problems):\nISSUE\n...".
  explicit ConfigError(std::vector<Issue> issues);
  /// "WHERE: ISSUE" for one issue, "WHERE: N problems: ISSUE; ISSUE" for more.
  ConfigError(const std::string& where, std::vector<Issue> issues);
  const std::vector<Issue>& issues() const { return issues_; }

 private:
  std::vector<Issue> issues_;
};

/// Throws ConfigError(where, issues) unless `issues` is empty (a constructor's refusal).
void refuse(const std::string& where, std::vector<Issue> issues);

/// Numeric range, closed [min, max] unless a side is marked open; either side may be
/// infinite.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;  ///< (min, ...: min itself is refused
  bool max_open = false;  ///< ..., max): max itself is refused
  /// True if x lies inside (false for NaN).
  bool contains(double x) const {
    return (min_open ? x > min : x >= min) && (max_open ? x < max : x <= max);
  }
  /// "[0, 10]", "(0, 86400]", ">= 1e-06", "> 0"; "" when unbounded.
  std::string str() const;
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
  /// True if the key exists and holds a scalar (marks nothing as read): for a key that
  /// is either a word or a mapping (`dds.security: off` or `{keystore: ...}`).
  bool is_scalar(const std::string& key) const;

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

  /// Number of issues recorded on the document so far (a reader tells whether the
  /// value it just read was accepted).
  std::size_t issue_count() const;
  /// True if an issue was recorded at `key` (dotted from the root), below it or above
  /// it: a later check of the same value would only repeat it in other words.
  bool reported(const std::string& key) const;
  /// The file this node belongs to (as named in its issues).
  const std::string& file() const;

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
  /// (the issue names the file, line and column), if it is larger than
  /// kMaxFileBytes (checked before reading), or nests deeper than kMaxDepth or holds
  /// a sequence or mapping longer than kMaxEntries (checked before a tree is built).
  static Document load(const std::string& file);
  /// Parses YAML text with the same limits; `name` stands in for the file name in
  /// messages (tests).
  static Document parse(const std::string& text, const std::string& name = "<string>");

  Node root() const;
  const std::string& file() const;

  /// Top-level sections read by other processes: marked read, not reported unknown.
  void ignore_sections(std::initializer_list<std::string> sections) const;

  /// Issues recorded so far plus unknown keys (present but never read); an issue
  /// recorded twice (two loaders reading one shared key) is listed once.
  std::vector<Issue> issues() const;
  /// Throws ConfigError if issues() is not empty.
  void finish() const;

 private:
  explicit Document(std::shared_ptr<DocState> s) : state_(std::move(s)) {}
  std::shared_ptr<DocState> state_;
};

}  // namespace hil::config
