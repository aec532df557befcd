// Typed configuration from YAML (no DDS in here).
//
// A component's parameters are one struct with its defaults in the struct and one
// `visit` method that lists every field once, with its rule:
//
//   struct VehicleParams {
//     double mass_kg = 0.80;
//     std::string name = "x500";
//     template <class V> void visit(V& v) {
//       v("mass_kg", mass_kg, greater_than(0.0));
//       v("name", name);
//     }
//     void validate(const ConfigPath& at) const;  // optional cross-field checks
//   };
//
// From that list the loader reads YAML (absent keys keep the default; unknown keys,
// wrong types and values out of range are a ConfigError naming file, key and line),
// and the dumper prints the values in force at start-up. Nothing is clamped silently.
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdio>
#include <limits>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace vlrr {

// Bad user input in a config, scene or similar YAML file: the message names the place.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Where a value lives: "file.yaml: nmpc.horizon.N (line 12)".
class ConfigPath {
 public:
  ConfigPath(std::string file, std::string key = {}) : file_(std::move(file)), key_(std::move(key)) {}
  ConfigPath child(const std::string& key) const;
  ConfigPath index(std::size_t i) const;
  std::string str() const;
  const std::string& key() const { return key_; }
  [[noreturn]] void fail(const std::string& what, const YAML::Node& node = YAML::Node()) const;

 private:
  std::string file_;
  std::string key_;
};

// A rule a numeric or string field must obey.
struct Rule {
  std::optional<double> min, max;
  bool min_open = false, max_open = false;
  std::vector<std::string> choices;  // for strings: allowed values (empty: any)
  bool finite = true;                // numbers must be finite
};
inline Rule any() { return {}; }
inline Rule at_least(double lo) { Rule r; r.min = lo; return r; }
inline Rule greater_than(double lo) { Rule r; r.min = lo; r.min_open = true; return r; }
inline Rule in_range(double lo, double hi) { Rule r; r.min = lo; r.max = hi; return r; }
inline Rule one_of(std::vector<std::string> c) { Rule r; r.choices = std::move(c); return r; }

namespace detail {
// A struct is "visitable" when it has a template visit(V&); detect it with the loader itself.
template <class T, class V, class = void>
struct visitable_with : std::false_type {};
template <class T, class V>
struct visitable_with<T, V, std::void_t<decltype(std::declval<T&>().visit(std::declval<V&>()))>> : std::true_type {};
template <class T, class = void>
struct has_validate : std::false_type {};
template <class T>
struct has_validate<T, std::void_t<decltype(std::declval<const T&>().validate(std::declval<const ConfigPath&>()))>>
    : std::true_type {};
template <class T>
struct is_vector : std::false_type {};
template <class T, class A>
struct is_vector<std::vector<T, A>> : std::true_type {};
template <class T>
struct is_array : std::false_type {};
template <class T, std::size_t N>
struct is_array<std::array<T, N>> : std::true_type {};
template <class T>
struct is_optional : std::false_type {};
template <class T>
struct is_optional<std::optional<T>> : std::true_type {};

void check_number(const ConfigPath& at, double v, const Rule& rule, const YAML::Node& node);
void check_string(const ConfigPath& at, const std::string& v, const Rule& rule, const YAML::Node& node);
}  // namespace detail

// Reads one YAML map into a visitable struct; rejects keys the struct does not list.
class ConfigLoader {
 public:
  ConfigLoader(const YAML::Node& map, ConfigPath at);

  template <class T>
  void operator()(const char* key, T& field, const Rule& rule = {}) {
    seen_.insert(key);
    const YAML::Node node = map_[key];
    if (!node.IsDefined() || node.IsNull()) return;  // absent: the default stands
    read(at_.child(key), node, field, rule);
  }

  // Throws if the map holds a key that no operator() call named.
  void finish() const;

  template <class T>
  static void read(const ConfigPath& at, const YAML::Node& node, T& field, const Rule& rule = {}) {
    if constexpr (detail::visitable_with<T, ConfigLoader>::value) {
      if (!node.IsMap()) at.fail("expected a map", node);
      ConfigLoader sub(node, at);
      field.visit(sub);
      sub.finish();
      if constexpr (detail::has_validate<T>::value) field.validate(at);
    } else if constexpr (detail::is_optional<T>::value) {
      typename T::value_type v{};
      if (field) v = *field;
      read(at, node, v, rule);
      field = v;
    } else if constexpr (detail::is_vector<T>::value) {
      if (!node.IsSequence()) at.fail("expected a list", node);
      T out;
      out.resize(node.size());
      for (std::size_t i = 0; i < node.size(); ++i) read(at.index(i), node[i], out[i], rule);
      field = std::move(out);
    } else if constexpr (detail::is_array<T>::value) {
      if (!node.IsSequence() || node.size() != field.size())
        at.fail("expected a list of " + std::to_string(field.size()) + " values", node);
      for (std::size_t i = 0; i < field.size(); ++i) read(at.index(i), node[i], field[i], rule);
    } else {
      scalar(at, node, field, rule);
    }
  }

 private:
  template <class T>
  static void scalar(const ConfigPath& at, const YAML::Node& node, T& field, const Rule& rule) {
    if (!node.IsScalar()) at.fail("expected a single value", node);
    if constexpr (std::is_same_v<T, bool>) {
      if (!YAML::convert<bool>::decode(node, field)) at.fail("expected true or false, got '" + node.Scalar() + "'", node);
    } else if constexpr (std::is_integral_v<T>) {
      long long v = 0;
      if (!YAML::convert<long long>::decode(node, v)) at.fail("expected an integer, got '" + node.Scalar() + "'", node);
      detail::check_number(at, static_cast<double>(v), rule, node);
      if (v < static_cast<long long>(std::numeric_limits<T>::min()) ||
          static_cast<unsigned long long>(v) > static_cast<unsigned long long>(std::numeric_limits<T>::max()))
        at.fail("integer out of range: " + node.Scalar(), node);
      field = static_cast<T>(v);
    } else if constexpr (std::is_floating_point_v<T>) {
      double v = 0;
      if (!YAML::convert<double>::decode(node, v)) at.fail("expected a number, got '" + node.Scalar() + "'", node);
      detail::check_number(at, v, rule, node);
      field = static_cast<T>(v);
    } else if constexpr (std::is_same_v<T, std::string>) {
      detail::check_string(at, node.Scalar(), rule, node);
      field = node.Scalar();
    } else {
      static_assert(sizeof(T) == 0, "ConfigLoader: unsupported field type");
    }
  }

  YAML::Node map_;
  ConfigPath at_;
  std::set<std::string> seen_;
};

// Writes a visitable struct back to YAML (for printing the values in force).
class ConfigDumper {
 public:
  template <class T>
  void operator()(const char* key, const T& field, const Rule& = {}) {
    out[key] = dump(field);
  }
  template <class T>
  static YAML::Node dump(const T& field) {
    if constexpr (detail::visitable_with<T, ConfigDumper>::value) {
      ConfigDumper d;
      const_cast<T&>(field).visit(d);
      return d.out;
    } else if constexpr (detail::is_optional<T>::value) {
      return field ? dump(*field) : YAML::Node();
    } else if constexpr (detail::is_vector<T>::value || detail::is_array<T>::value) {
      YAML::Node seq(YAML::NodeType::Sequence);
      for (const auto& e : field) seq.push_back(dump(e));
      return seq;
    } else if constexpr (std::is_floating_point_v<T>) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.12g", static_cast<double>(field));  // 0.8, not 0.80000000000000004
      return YAML::Node(std::string(buf));
    } else {
      return YAML::Node(field);
    }
  }
  YAML::Node out{YAML::NodeType::Map};
};

// Parses a YAML file; a missing file or a syntax error is a ConfigError with file and line.
YAML::Node load_yaml_file(const std::string& path);
YAML::Node load_yaml_string(const std::string& text, const std::string& name);

// Loads T from a parsed document (or from its `section` map when given). Absent section: defaults.
template <class T>
T load_config(const YAML::Node& doc, const std::string& file, const std::string& section = {}) {
  T value{};
  if (!section.empty() && doc.IsDefined() && !doc.IsNull() && !doc.IsMap())
    ConfigPath(file).fail("expected a map at the top level", doc);
  // Constructed, not assigned: a missing key of a const map is an invalid node, and
  // assigning one to a Node throws YAML::InvalidNode.
  const YAML::Node node = section.empty() ? doc : (doc.IsMap() ? doc[section] : YAML::Node());
  const ConfigPath at = section.empty() ? ConfigPath(file) : ConfigPath(file).child(section);
  if (!node.IsDefined() || node.IsNull()) {
    if constexpr (detail::has_validate<T>::value) value.validate(at);
    return value;
  }
  ConfigLoader::read(at, node, value);
  return value;
}

template <class T>
T load_config_file(const std::string& path, const std::string& section = {}) {
  return load_config<T>(load_yaml_file(path), path, section);
}

// The values in force, as YAML text (for the start-up log).
template <class T>
std::string dump_config(const T& value) {
  YAML::Emitter e;
  e << ConfigDumper::dump(value);
  return e.c_str();
}

}  // namespace vlrr
