#include "participants/lib/bag/qos_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <utility>

namespace vlrr::bag {

namespace {

// Names as metadata version 9 spells them (rmw's *_to_str), index = rmw integer.
const std::array<const char*, 4> kHistoryNames{"system_default", "keep_last", "keep_all", "unknown"};
const std::array<const char*, 5> kReliabilityNames{"system_default", "reliable", "best_effort", "unknown",
                                                   "best_available"};
const std::array<const char*, 5> kDurabilityNames{"system_default", "transient_local", "volatile", "unknown",
                                                  "best_available"};
const std::array<const char*, 6> kLivelinessNames{"system_default", "automatic", "manual_by_node",
                                                  "manual_by_topic", "unknown", "best_available"};

template <std::size_t N>
int enum_value(const YAML::Node& n, const std::array<const char*, N>& names, const char* key) {
  if (!n) return -1;
  const std::string s = n.as<std::string>();
  for (std::size_t i = 0; i < N; ++i)
    if (s == names[i]) return static_cast<int>(i);
  try {
    const int v = n.as<int>();
    if (v >= 0 && static_cast<std::size_t>(v) < N) return v;
  } catch (const YAML::Exception&) {
  }
  throw QosYamlError(std::string("offered_qos_profiles: ") + key + ": unknown value '" + s + "'");
}

int64_t duration_ns(const YAML::Node& n, const char* key) {
  if (!n) return 0;
  if (!n.IsMap()) throw QosYamlError(std::string("offered_qos_profiles: ") + key + ": expected {sec, nsec}");
  const int64_t sec = n["sec"] ? n["sec"].as<int64_t>() : 0;
  const uint64_t nsec = n["nsec"] ? n["nsec"].as<uint64_t>() : 0;
  // Infinite, in its two spellings: INT64_MAX ns split in sec/nsec, and Foxy's {INT32_MAX, UINT32_MAX}.
  if ((sec == 9223372036LL && nsec == 854775807ULL) || (sec == 2147483647LL && nsec == 4294967295ULL))
    return kInfinite;
  if (sec < 0) throw QosYamlError(std::string("offered_qos_profiles: ") + key + ": negative duration");
  if (sec >= kInfinite / 1000000000LL) return kInfinite;
  const int64_t v = sec * 1000000000LL;
  return nsec >= static_cast<uint64_t>(kInfinite - v) ? kInfinite : v + static_cast<int64_t>(nsec);
}

YAML::Node duration_node(int64_t ns) {
  YAML::Node n;
  if (ns == kInfinite) {
    n["sec"] = 9223372036LL;
    n["nsec"] = 854775807LL;
  } else {
    n["sec"] = ns / 1000000000LL;
    n["nsec"] = ns % 1000000000LL;
  }
  return n;
}

}  // namespace

bool QosProfile::operator==(const QosProfile& o) const {
  return history == o.history && depth == o.depth && reliability == o.reliability && durability == o.durability &&
         deadline_ns == o.deadline_ns && lifespan_ns == o.lifespan_ns && liveliness == o.liveliness &&
         liveliness_lease_ns == o.liveliness_lease_ns &&
         avoid_ros_namespace_conventions == o.avoid_ros_namespace_conventions;
}

std::string qos_profiles_to_yaml(const std::vector<QosProfile>& profiles, int metadata_version) {
  if (profiles.empty()) return "";
  const bool names = metadata_version >= 9;
  YAML::Node list(YAML::NodeType::Sequence);
  for (const auto& p : profiles) {
    YAML::Node n;
    auto put = [&](const char* key, int v, const char* name) {
      if (names) n[key] = name;
      else n[key] = v;
    };
    put("history", static_cast<int>(p.history), kHistoryNames.at(static_cast<std::size_t>(p.history)));
    n["depth"] = p.depth;
    put("reliability", static_cast<int>(p.reliability), kReliabilityNames.at(static_cast<std::size_t>(p.reliability)));
    put("durability", static_cast<int>(p.durability), kDurabilityNames.at(static_cast<std::size_t>(p.durability)));
    n["deadline"] = duration_node(p.deadline_ns);
    n["lifespan"] = duration_node(p.lifespan_ns);
    put("liveliness", static_cast<int>(p.liveliness), kLivelinessNames.at(static_cast<std::size_t>(p.liveliness)));
    n["liveliness_lease_duration"] = duration_node(p.liveliness_lease_ns);
    n["avoid_ros_namespace_conventions"] = p.avoid_ros_namespace_conventions;
    list.push_back(n);
  }
  YAML::Emitter out;
  out << list;
  return out.c_str();
}

std::vector<QosProfile> qos_profiles_from_yaml(const std::string& text) {
  std::vector<QosProfile> out;
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) return out;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw QosYamlError(std::string("offered_qos_profiles: not YAML: ") + e.what());
  }
  if (root.IsNull()) return out;
  if (!root.IsSequence()) throw QosYamlError("offered_qos_profiles: expected a list of QoS maps");
  try {
    for (const auto& n : root) {
      if (!n.IsMap()) throw QosYamlError("offered_qos_profiles: expected a list of QoS maps");
      QosProfile p;
      if (int v = enum_value(n["history"], kHistoryNames, "history"); v >= 0) p.history = static_cast<History>(v);
      if (n["depth"]) p.depth = n["depth"].as<uint32_t>();
      if (int v = enum_value(n["reliability"], kReliabilityNames, "reliability"); v >= 0)
        p.reliability = static_cast<Reliability>(v);
      if (int v = enum_value(n["durability"], kDurabilityNames, "durability"); v >= 0)
        p.durability = static_cast<Durability>(v);
      p.deadline_ns = duration_ns(n["deadline"], "deadline");
      p.lifespan_ns = duration_ns(n["lifespan"], "lifespan");
      if (int v = enum_value(n["liveliness"], kLivelinessNames, "liveliness"); v >= 0)
        p.liveliness = static_cast<Liveliness>(v);
      p.liveliness_lease_ns = duration_ns(n["liveliness_lease_duration"], "liveliness_lease_duration");
      if (n["avoid_ros_namespace_conventions"])
        p.avoid_ros_namespace_conventions = n["avoid_ros_namespace_conventions"].as<bool>();
      out.push_back(p);
    }
  } catch (const YAML::Exception& e) {
    throw QosYamlError(std::string("offered_qos_profiles: bad value: ") + e.what());
  }
  return out;
}

QosProfile playback_qos(const std::vector<QosProfile>& offers) {
  QosProfile q;  // reliable, volatile, keep last 10
  if (offers.empty()) return q;
  const bool all_reliable = std::all_of(offers.begin(), offers.end(),
                                        [](const QosProfile& o) { return o.reliability == Reliability::Reliable; });
  const bool all_transient = std::all_of(
      offers.begin(), offers.end(), [](const QosProfile& o) { return o.durability == Durability::TransientLocal; });
  q.reliability = all_reliable ? Reliability::Reliable : Reliability::BestEffort;
  q.durability = all_transient ? Durability::TransientLocal : Durability::Volatile;
  uint32_t depth = 0;
  bool keep_all = false;
  for (const auto& o : offers) {
    if (o.history == History::KeepAll) keep_all = true;
    if (o.history == History::KeepLast) depth = std::max(depth, o.depth);
  }
  q.history = keep_all ? History::KeepAll : History::KeepLast;
  q.depth = keep_all ? 0 : (depth > 0 ? depth : 10);
  const QosProfile& first = offers.front();
  q.deadline_ns = first.deadline_ns;
  q.lifespan_ns = first.lifespan_ns;
  q.liveliness = first.liveliness;
  q.liveliness_lease_ns = first.liveliness_lease_ns;
  q.avoid_ros_namespace_conventions = first.avoid_ros_namespace_conventions;
  return q;
}

}  // namespace vlrr::bag
