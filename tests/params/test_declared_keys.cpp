// Every declared key of every scenario section, generated from the declarations: it
// loads, its default round-trips (giving it changes nothing), and a value outside its
// range is refused with file, key, expected and found. A new declaration is tested
// without writing a test for it.
#include "hil/params/catalog.hpp"

#include "hil/config/config.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

using hil::config::Document;
using hil::config::Issue;
using hil::config::Row;
using hil::params::DeclarationSet;

// The smallest scenario every loader accepts: only the required keys (the gateway
// requires the cluster's size and wheel speed).
const char* kBase = R"(
run: {dt_s: 0.01, duration_s: 1}
cluster: {count: 4, wheel_speed_rad_s: 1047.2}
spacecraft: {}
initial: {gimbal_deg: [0, 0, 0, 0]}
controller: {}
gateway: {}
)";

// Required keys whose code default is no valid file value.
const std::map<std::string, std::string> kSample = {{"expect.figures[].figure", "final_roll_error_deg"},
                                                     {"gateway.modbus.connections[].units", "[1]"}};

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : path) {
    if (c == '.') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  return parts;
}

std::string parent_of(const std::string& path) {
  const auto dot = path.rfind('.');
  return dot == std::string::npos ? "" : path.substr(0, dot);
}

std::string leaf_of(const std::string& path) { return path.substr(path.rfind('.') + 1); }

// "controller.targets[].t_s" -> "controller.targets[0].t_s" (the key a reader names).
std::string first_entry(std::string path) {
  for (auto p = path.find("[]"); p != std::string::npos; p = path.find("[]")) path.replace(p, 2, "[0]");
  return path;
}

bool under(const std::string& path, const std::string& section) {
  return path == section || path.compare(0, section.size() + 1, section + ".") == 0 ||
         path.compare(0, section.size() + 1, section + "[") == 0;
}

std::string num(double v) {
  std::ostringstream o;
  o.precision(12);
  o << v;
  return o.str();
}

// A value the declaration accepts: its default, or for keys without one a value in range.
std::string sample(const Row& r) {
  if (auto it = kSample.find(r.path); it != kSample.end()) return it->second;
  if (!r.value_yaml.empty() && r.value_yaml != "[]") return r.value_yaml;
  if (r.kind == Row::Kind::kChoice) return r.choices.front();
  if (r.kind == Row::Kind::kNumber || r.kind == Row::Kind::kInteger)
    return std::isfinite(r.bounds.min) ? num(r.bounds.min) : "0";
  if (r.kind == Row::Kind::kVector) {
    std::string s = "[";
    for (std::size_t i = 0; i < r.size.min; ++i) s += i ? ", 0" : "0";
    return s + "]";
  }
  return r.value_yaml;
}

// A number outside [min, max] (the open bound itself when the range is open), or ""
// when there is none (unbounded).
std::string outside(const hil::config::Range& b, bool integer) {
  double x = 0.0;
  if (b.min_open) x = b.min;
  else if (b.max_open) x = b.max;
  else if (std::isfinite(b.max)) x = b.max + std::max(1.0, std::abs(b.max));
  else if (std::isfinite(b.min)) x = b.min - std::max(1.0, std::abs(b.min));
  else return "";
  return integer ? std::to_string(std::llround(x)) : num(x);
}

// A whole scenario: kBase with `path` set to `value` (YAML), every container on the way
// created with its required keys, and the `when` condition of the key set.
class Scenario {
 public:
  explicit Scenario(const std::vector<Row>& rows) : rows_(rows), root_(YAML::Load(kBase)) {}

  void set(const Row& target, const std::string& value) {
    if (!target.condition_key.empty()) put(target.condition_key, target.condition_value);
    put(target.path, value, &target);
  }

  std::string text() const {
    YAML::Emitter e;
    e << root_;
    return e.c_str();
  }

 private:
  // The node at a "[]"-path, creating mappings and lists (list entries filled with
  // their required keys, as many as the list needs at least).
  YAML::Node at(const std::string& path, const Row* target) {
    YAML::Node n = root_;
    std::string so_far;
    for (const auto& part : split_path(path)) {
      const bool entry = part.size() > 2 && part.compare(part.size() - 2, 2, "[]") == 0;
      const std::string key = entry ? part.substr(0, part.size() - 2) : part;
      so_far += (so_far.empty() ? "" : ".") + key;
      YAML::Node child = n[key];
      if (!child.IsDefined() || child.IsNull()) {
        child = entry ? YAML::Node(YAML::NodeType::Sequence) : YAML::Node(YAML::NodeType::Map);
        n[key] = child;
        if (!entry) fill_required(so_far, child, target);
      }
      if (entry) {
        const Row* list = find(so_far);
        const std::size_t want = std::max<std::size_t>(1, list ? list->size.min : 1);
        while (child.size() < want) {  // the key under test goes into entry 0 only
          YAML::Node e(YAML::NodeType::Map);
          fill_required(so_far + "[]", e, child.size() == 0 ? target : nullptr);
          child.push_back(e);
        }
        n.reset(child[0]);  // rebinds (operator= would overwrite the node n refers to)
        so_far += "[]";
      } else {
        n.reset(child);
      }
    }
    return n;
  }

  void put(const std::string& path, const std::string& value, const Row* target = nullptr) {
    YAML::Node parent = at(parent_of(path), target);
    parent[leaf_of(path)] = YAML::Load(value);
  }

  // The required keys of a new container (leaving out the target's alternatives).
  void fill_required(const std::string& container, YAML::Node node, const Row* target) {
    for (const auto& r : rows_) {
      if (parent_of(r.path) != container || (target && r.path == target->path)) continue;
      const bool alternative_of_target = target && !r.one_of.empty() && r.one_of == target->one_of;
      const bool first_alternative = !r.one_of.empty() && r.one_of.substr(0, r.one_of.find(' ')) == leaf_of(r.path);
      if (r.kind == Row::Kind::kList && r.required) {
        YAML::Node list(YAML::NodeType::Sequence);
        for (std::size_t i = 0; i < std::max<std::size_t>(1, r.size.min); ++i) {
          YAML::Node e(YAML::NodeType::Map);
          fill_required(r.path + "[]", e, target);
          list.push_back(e);
        }
        node[leaf_of(r.path)] = list;
      } else if ((r.required && r.kind != Row::Kind::kSection) || (first_alternative && !alternative_of_target)) {
        node[leaf_of(r.path)] = YAML::Load(sample(r));
      }
    }
  }

  const Row* find(const std::string& path) const {
    for (const auto& r : rows_)
      if (r.path == path) return &r;
    return nullptr;
  }

  const std::vector<Row>& rows_;
  YAML::Node root_;
};

// The issues of `yaml` within the set's sections, and the set's rows of what it loaded.
std::vector<Issue> load(const DeclarationSet& set, const std::string& yaml, std::vector<Row>* loaded = nullptr) {
  const auto doc = Document::parse(yaml, "keys.yaml");
  const auto rows = set.load(doc.root());
  if (loaded) *loaded = rows;
  std::vector<Issue> mine;
  for (const auto& i : doc.issues())
    for (const auto& s : set.sections)
      if (under(i.key, s)) mine.push_back(i);
  return mine;
}

std::string listing(const std::vector<Issue>& issues) {
  std::string s;
  for (const auto& i : issues) s += "\n  " + i.str();
  return s;
}

// The loaded values of every row (the raw numbers inside and the YAML form).
std::map<std::string, std::string> values(const std::vector<Row>& rows) {
  std::map<std::string, std::string> out;
  for (const auto& r : rows) {
    std::ostringstream o;
    o.precision(17);
    for (double x : r.raw) o << x << " ";
    out[r.path] = r.value_yaml + " | " + o.str();
  }
  return out;
}

bool is_key(const Row& r) { return r.kind != Row::Kind::kSection && r.kind != Row::Kind::kList; }

class DeclaredKeys : public ::testing::TestWithParam<std::string> {
 protected:
  const DeclarationSet& set() const {
    for (const auto& s : hil::params::declaration_sets())
      if (s.name == GetParam()) return s;
    throw std::runtime_error("no set " + GetParam());
  }
  void SetUp() override { ::unsetenv("HIL_DOMAIN_ID"); }  // the dds loader would take it
};

}  // namespace

TEST_P(DeclaredKeys, TheSmallestScenarioLoadsCleanly) {
  const auto issues = load(set(), kBase);
  EXPECT_TRUE(issues.empty()) << listing(issues);
}

TEST_P(DeclaredKeys, EveryKeyLoadsAndItsDefaultChangesNothing) {
  const auto rows = set().defaults();
  int tested = 0;
  for (const auto& r : rows) {
    if (!is_key(r)) continue;
    Scenario given(rows), without(rows);
    given.set(r, sample(r));
    std::vector<Row> with_key, without_key;
    const auto issues = load(set(), given.text(), &with_key);
    EXPECT_TRUE(issues.empty()) << r.path << " = " << sample(r) << listing(issues) << "\n" << given.text();
    ++tested;
    // Round trip: the default written out loads as the default left out (same context:
    // the key's condition and the required keys around it).
    if (r.required || !r.one_of.empty() || r.value_yaml.empty() || r.value_yaml == "[]" || kSample.count(r.path))
      continue;
    without.set(r, sample(r));
    const std::string text = without.text();
    YAML::Node doc = YAML::Load(text);
    // Remove the key again: walk the path (list entries are entry 0).
    YAML::Node n = doc;
    const auto parts = split_path(r.path);
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      const bool entry = parts[i].size() > 2 && parts[i].compare(parts[i].size() - 2, 2, "[]") == 0;
      n.reset(entry ? n[parts[i].substr(0, parts[i].size() - 2)][0] : n[parts[i]]);
    }
    n.remove(leaf_of(r.path));
    YAML::Emitter e;
    e << doc;
    const auto issues0 = load(set(), e.c_str(), &without_key);
    EXPECT_TRUE(issues0.empty()) << r.path << listing(issues0);
    EXPECT_EQ(values(with_key), values(without_key)) << r.path << ": its default " << r.value_yaml
                                                     << " loads differently from leaving it out";
  }
  EXPECT_GT(tested, 0);
}

TEST_P(DeclaredKeys, EveryValueOutsideItsRangeIsRefusedWithFileKeyExpectedFound) {
  const auto rows = set().defaults();
  for (const auto& r : rows) {
    if (!is_key(r)) continue;
    std::string bad, x, key = first_entry(r.path), expected;
    switch (r.kind) {
      case Row::Kind::kNumber:
      case Row::Kind::kInteger:
        bad = outside(r.bounds, r.kind == Row::Kind::kInteger);
        expected = r.bounds.str();
        break;
      case Row::Kind::kVector:
      case Row::Kind::kInterval:
      case Row::Kind::kInertia: {
        x = outside(r.bounds, false);
        if (x.empty()) continue;
        std::size_t n = r.kind == Row::Kind::kInertia ? 3 : r.size.min;
        bad = "[" + x;
        for (std::size_t i = 1; i < n; ++i) bad += ", 0";
        bad += "]";
        key += "[0]";
        expected = r.bounds.str();
        break;
      }
      case Row::Kind::kChoice:
        bad = "no_such_choice";
        expected = r.choices.front();
        break;
      case Row::Kind::kBoolean:
        bad = "maybe";
        expected = "true or false";
        break;
      default:
        continue;  // any string is a string
    }
    if (bad.empty()) continue;  // unbounded: every finite number is in range
    Scenario s(rows);
    s.set(r, bad);
    const auto issues = load(set(), s.text());
    const Issue* found = nullptr;
    for (const auto& i : issues)
      if (i.key == key) found = &i;
    ASSERT_NE(found, nullptr) << r.path << " = " << bad << " accepted" << listing(issues) << "\n" << s.text();
    EXPECT_EQ(found->file, "keys.yaml");
    EXPECT_NE(found->expected.find(expected), std::string::npos) << found->str();
    if (r.kind == Row::Kind::kNumber || r.kind == Row::Kind::kInteger) EXPECT_EQ(found->found, bad) << found->str();
    else if (r.kind == Row::Kind::kChoice || r.kind == Row::Kind::kBoolean)
      EXPECT_NE(found->found.find(bad), std::string::npos) << found->str();
    else
      EXPECT_EQ(found->found, x) << found->str();
  }
}

TEST_P(DeclaredKeys, EveryKeyHasAMeaningAndARangeOrChoices) {
  for (const auto& r : set().defaults()) {
    EXPECT_FALSE(r.meaning.empty()) << r.path;
    EXPECT_FALSE(r.range.empty()) << r.path;
    EXPECT_FALSE(r.shown_default.empty()) << r.path;
    if (is_key(r) && leaf_of(r.path).find("_deg") != std::string::npos) {
      EXPECT_EQ(r.unit.rfind("deg", 0), 0u) << r.path;  // a key in degrees says so, and is read as such
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Sections, DeclaredKeys,
                         ::testing::Values("run", "dds", "cluster", "plant", "controller", "expect", "gateway"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });
