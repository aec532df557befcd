// The ROS 2 graph: what makes our processes ROS 2 nodes to `ros2 node list`, `ros2 node
// info` and `ros2 topic info -v`. rmw publishes, per DDS participant, one
// rmw_dds_common/msg/ParticipantEntitiesInfo on the DDS topic "ros_discovery_info"
// (reliable, transient local, keep last 1: profile reliable_transient_local), listing its
// nodes with the Gids of their readers and writers; and it puts "enclave=<path>;" in the
// participant's USER_DATA. Each dds::Participant is one node here: namespace from
// QosOptions::ros_namespace, name = participant name.
//
// Gid layouts: Humble's 24 bytes (the 16-byte GUID, then zeros; rmw_dds_common up to
// Humble) or Iron-and-later's 16 bytes; the DDS type name is the same, so pick the one
// the ROS 2 distribution on the other side reads ("humble" | "iron"; "off": none).
//
// Invariant: the published sample lists exactly the entities added so far; every add
// republishes it. Thread-safe.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace eprosima::fastdds::dds {
class DomainParticipant;
class Publisher;
class DataWriter;
class Topic;
}  // namespace eprosima::fastdds::dds
namespace eprosima::fastrtps::rtps {
struct GUID_t;
}  // namespace eprosima::fastrtps::rtps

namespace vlrr::dds {

using Guid = std::array<uint8_t, 16>;  // GUID prefix (12 bytes), entity id (4 bytes)

// The DDS topic of the ROS 2 graph (not a ROS topic: no "rt/" prefix).
inline constexpr const char* kRosDiscoveryInfoTopic = "ros_discovery_info";
// The DDS type on it (the same for both Gid layouts).
inline constexpr const char* kParticipantEntitiesInfoType = "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_";

// The 16 bytes of a DDS GUID, as rmw copies them into a Gid.
Guid guid_bytes(const eprosima::fastrtps::rtps::GUID_t& guid);

// Participant USER_DATA as rmw sets it: "enclave=<enclave>;" ("/" when empty).
std::vector<uint8_t> ros_user_data(const std::string& enclave);

// A ROS 2 node name for a participant name: characters outside [A-Za-z0-9_] become '_',
// and a leading digit gets a '_' before it ("mocap-ingest" -> "mocap_ingest").
std::string ros_node_name(const std::string& participant_name);

class RosGraph {
 public:
  enum class Layout { Humble, Iron };
  // Layout for "humble" or "iron"; throws ConfigError (naming the option) otherwise.
  static Layout layout_of(const std::string& name);

  // Creates the ros_discovery_info writer on `participant` (its topic, type and a writer
  // with profile reliable_transient_local) and publishes the node with no entities.
  // Throws ConfigError when DDS refuses. `ros_namespace` must start with '/'.
  RosGraph(eprosima::fastdds::dds::DomainParticipant* participant, eprosima::fastdds::dds::Publisher* publisher,
           Layout layout, const std::string& ros_namespace, const std::string& node_name);
  // Deletes the writer and the topic (call before the participant is deleted).
  ~RosGraph();
  RosGraph(const RosGraph&) = delete;
  RosGraph& operator=(const RosGraph&) = delete;

  void add_writer(const Guid& writer_guid);
  void add_reader(const Guid& reader_guid);

  Layout layout() const { return layout_; }
  const std::string& node_namespace() const { return namespace_; }
  const std::string& node_name() const { return name_; }
  uint64_t published() const;  // samples written so far

 private:
  void publish_locked();

  eprosima::fastdds::dds::DomainParticipant* participant_;
  eprosima::fastdds::dds::Publisher* publisher_;
  eprosima::fastdds::dds::Topic* topic_ = nullptr;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  Layout layout_;
  std::string namespace_, name_;
  Guid participant_guid_{};
  mutable std::mutex mutex_;
  std::vector<Guid> writers_, readers_;
  uint64_t published_ = 0;
};

}  // namespace vlrr::dds
