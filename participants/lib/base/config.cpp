#include "participants/lib/base/config.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace vlrr {

ConfigPath ConfigPath::child(const std::string& key) const {
  return ConfigPath(file_, key_.empty() ? key : key_ + "." + key);
}

ConfigPath ConfigPath::index(std::size_t i) const {
  return ConfigPath(file_, key_ + "[" + std::to_string(i) + "]");
}

std::string ConfigPath::str() const {
  if (key_.empty()) return file_;
  return file_ + ": " + key_;
}

void ConfigPath::fail(const std::string& what, const YAML::Node& node) const {
  std::string msg = str() + ": " + what;
  if (node.IsDefined() && node.Mark().line >= 0) msg += " (line " + std::to_string(node.Mark().line + 1) + ")";
  throw ConfigError(msg);
}

namespace detail {

static std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void check_number(const ConfigPath& at, double v, const Rule& rule, const YAML::Node& node) {
  if (rule.finite && !std::isfinite(v)) at.fail("must be a finite number, got " + num(v), node);
  if (rule.min && (rule.min_open ? !(v > *rule.min) : !(v >= *rule.min)))
    at.fail(std::string("must be ") + (rule.min_open ? "> " : ">= ") + num(*rule.min) + ", got " + num(v), node);
  if (rule.max && (rule.max_open ? !(v < *rule.max) : !(v <= *rule.max)))
    at.fail(std::string("must be ") + (rule.max_open ? "< " : "<= ") + num(*rule.max) + ", got " + num(v), node);
}

void check_string(const ConfigPath& at, const std::string& v, const Rule& rule, const YAML::Node& node) {
  if (rule.choices.empty()) return;
  for (const auto& c : rule.choices)
    if (c == v) return;
  std::string list;
  for (const auto& c : rule.choices) list += (list.empty() ? "" : ", ") + c;
  at.fail("must be one of {" + list + "}, got '" + v + "'", node);
}

}  // namespace detail

ConfigLoader::ConfigLoader(const YAML::Node& map, ConfigPath at) : map_(map), at_(std::move(at)) {}

void ConfigLoader::finish() const {
  for (const auto& kv : map_) {
    const std::string key = kv.first.as<std::string>();
    if (seen_.count(key) == 0) {
      std::string known;
      for (const auto& k : seen_) known += (known.empty() ? "" : ", ") + k;
      at_.child(key).fail("unknown key (known keys: " + known + ")", kv.first);
    }
  }
}

YAML::Node load_yaml_string(const std::string& text, const std::string& name) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(name + ": YAML syntax error at line " + std::to_string(e.mark.line + 1) + ", column " +
                      std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
}

YAML::Node load_yaml_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open file");
  std::stringstream buf;
  buf << in.rdbuf();
  return load_yaml_string(buf.str(), path);
}

}  // namespace vlrr
