// A bag's metadata: `metadata.yaml` beside the .db3 files (key rosbag2_bagfile_information),
// which `ros2 bag info` prints and `ros2 bag play` needs. The emitter writes version 5,
// field for field as ROS 2 Humble does; the parser reads versions 1 to 9 (fields a version
// does not have keep their defaults; unknown fields are ignored).
//
// Times are int64 nanoseconds since the Unix epoch; a bag without messages has
// starting_time INT64_MAX and duration 0, as rosbag2 writes it.
#pragma once

#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace vlrr::bag {

// The metadata version this writer produces (ROS 2 Humble) and the newest it reads (Jazzy).
constexpr int kWrittenMetadataVersion = 5;
constexpr int kNewestMetadataVersion = 9;
constexpr int64_t kNoStartingTime = std::numeric_limits<int64_t>::max();

struct TopicInfo {
  std::string name;                          // ROS name, "/vlrr/odom"
  std::string type;                          // "nav_msgs/msg/Odometry" (old bags: "pkg/Name")
  std::string serialization_format = "cdr";
  std::string offered_qos_profiles;          // YAML string (qos_yaml.hpp); "" in old bags (v9's list: as text)
  std::string type_description_hash;        // metadata version 8 on; "" before
  uint64_t message_count = 0;
  // The full ROS 2 message definition (.msg text and its dependencies, as rosbag2 stores it):
  // an MCAP schema's data, an Iron+ sqlite3 bag's message_definitions row; "" when unknown.
  // Not in metadata.yaml.
  std::string message_definition;
};

struct FileInfo {
  std::string path;                        // relative to the bag directory
  int64_t starting_time_ns = kNoStartingTime;
  int64_t duration_ns = 0;
  uint64_t message_count = 0;
};

struct BagMetadata {
  int version = kWrittenMetadataVersion;
  std::string storage_identifier = "sqlite3";
  std::vector<std::string> relative_file_paths;
  int64_t duration_ns = 0;
  int64_t starting_time_ns = kNoStartingTime;
  uint64_t message_count = 0;
  std::vector<TopicInfo> topics;  // topics_with_message_count
  std::string compression_format;
  std::string compression_mode;
  std::vector<FileInfo> files;    // version 5 on
  std::string ros_distro;         // version 7 on
};

class MetadataError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// metadata.yaml text (version 5 layout whatever `m.version` says). Without the root key
// rosbag2_bagfile_information, it is what the .db3's metadata table holds.
std::string metadata_to_yaml(const BagMetadata& m, bool with_root_key = true);
// Parses metadata.yaml text; `where` names the file in errors. Throws MetadataError.
BagMetadata metadata_from_yaml(const std::string& text, const std::string& where);
// The same for the file `dir`/metadata.yaml.
BagMetadata read_metadata_file(const std::string& dir);
// Writes `dir`/metadata.yaml (through a temporary file and a rename). Throws std::runtime_error.
void write_metadata_file(const std::string& dir, const BagMetadata& m);

}  // namespace vlrr::bag
