// The offered QoS of a recorded topic, as rosbag2 stores it: `offered_qos_profiles` is a
// YAML string, a list of one map per writer seen (history, depth, reliability, durability,
// deadline, lifespan, liveliness, liveliness_lease_duration, avoid_ros_namespace_conventions).
// Enums are rmw's integers up to metadata version 8 and lower-case names from version 9;
// durations are {sec, nsec}. The parser takes both; the writer emits Humble's integers.
//
// Durations here are int64 nanoseconds: 0 is rmw's "default", kInfinite is infinite. Both
// spellings of infinite that bags hold ({9223372036, 854775807} since Galactic and
// {2147483647, 4294967295} from Foxy) read as kInfinite.
#pragma once

#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace vlrr::bag {

constexpr int64_t kInfinite = std::numeric_limits<int64_t>::max();

// rmw's numbering (rmw/types.h), the integers of metadata versions up to 8.
enum class History { SystemDefault = 0, KeepLast = 1, KeepAll = 2, Unknown = 3 };
enum class Reliability { SystemDefault = 0, Reliable = 1, BestEffort = 2, Unknown = 3, BestAvailable = 4 };
enum class Durability { SystemDefault = 0, TransientLocal = 1, Volatile = 2, Unknown = 3, BestAvailable = 4 };
enum class Liveliness { SystemDefault = 0, Automatic = 1, ManualByNode = 2, ManualByTopic = 3, Unknown = 4,
                        BestAvailable = 5 };

struct QosProfile {
  History history = History::KeepLast;
  uint32_t depth = 10;
  Reliability reliability = Reliability::Reliable;
  Durability durability = Durability::Volatile;
  int64_t deadline_ns = 0;                 // [ns] 0: default (none); kInfinite: none
  int64_t lifespan_ns = 0;                 // [ns] 0: default (none); kInfinite: none
  Liveliness liveliness = Liveliness::Automatic;
  int64_t liveliness_lease_ns = 0;         // [ns] 0: default (none); kInfinite: none
  bool avoid_ros_namespace_conventions = false;

  bool operator==(const QosProfile& o) const;
};

// A malformed offered_qos_profiles string.
class QosYamlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The YAML string rosbag2 stores: integers for metadata_version < 9, names from 9 on.
// An empty list gives "".
std::string qos_profiles_to_yaml(const std::vector<QosProfile>& profiles, int metadata_version = 5);
// Parses either spelling; "" (old bags) gives an empty list. Throws QosYamlError.
std::vector<QosProfile> qos_profiles_from_yaml(const std::string& text);

// The QoS to replay a topic with, from the offers recorded (rosbag2's rule): reliable only
// if every writer was, transient local only if every writer was; keep-last with the largest
// recorded depth (10 when no writer's history was known), keep-all if any writer kept all;
// deadline, lifespan and liveliness of the first offer. No offers: reliable, volatile, 10.
QosProfile playback_qos(const std::vector<QosProfile>& offers);

// True when a value means "no limit" (0 default or kInfinite).
inline bool unlimited(int64_t ns) { return ns == 0 || ns == kInfinite; }

}  // namespace vlrr::bag
