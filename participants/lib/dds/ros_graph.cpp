#include "participants/lib/dds/ros_graph.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <cstring>

#include "participants/lib/base/config.hpp"
#include "rmw_dds_common/iron/IronParticipantEntitiesInfoPubSubTypes.h"
#include "rmw_dds_common/msg/ParticipantEntitiesInfoPubSubTypes.h"

namespace vlrr::dds {

namespace fdds = eprosima::fastdds::dds;

namespace {

// The QoS rmw gives ros_discovery_info (reliable, transient local, keep last 1).
constexpr const char* kProfile = "reliable_transient_local";

// One sample in either layout: the Gid is the GUID, zero-padded to the layout's size.
template <class Info>
Info make_info(const Guid& participant, const std::string& ns, const std::string& name, const std::vector<Guid>& readers,
               const std::vector<Guid>& writers) {
  using Node = typename std::decay_t<decltype(std::declval<Info>().node_entities_info_seq())>::value_type;
  using Gid = std::decay_t<decltype(std::declval<Info>().gid())>;
  auto gid = [](const Guid& g) {
    Gid out;
    out.data().fill(0);
    std::memcpy(out.data().data(), g.data(), g.size());
    return out;
  };
  Node node;
  node.node_namespace(ns);
  node.node_name(name);
  for (const auto& r : readers) node.reader_gid_seq().push_back(gid(r));
  for (const auto& w : writers) node.writer_gid_seq().push_back(gid(w));
  Info info;
  info.gid(gid(participant));
  info.node_entities_info_seq().push_back(std::move(node));
  return info;
}

}  // namespace

Guid guid_bytes(const eprosima::fastrtps::rtps::GUID_t& g) {
  Guid out{};
  std::memcpy(out.data(), g.guidPrefix.value, 12);
  std::memcpy(out.data() + 12, g.entityId.value, 4);
  return out;
}

std::vector<uint8_t> ros_user_data(const std::string& enclave) {
  const std::string s = "enclave=" + (enclave.empty() ? std::string("/") : enclave) + ";";
  return {s.begin(), s.end()};
}

std::string ros_node_name(const std::string& participant_name) {
  std::string out;
  for (char c : participant_name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    out.push_back(ok ? c : '_');
  }
  if (out.empty() || (out[0] >= '0' && out[0] <= '9')) out.insert(out.begin(), '_');
  return out;
}

RosGraph::Layout RosGraph::layout_of(const std::string& name) {
  if (name == "humble") return Layout::Humble;
  if (name == "iron") return Layout::Iron;
  throw ConfigError("ros_graph: must be humble, iron or off, got '" + name + "'");
}

RosGraph::RosGraph(fdds::DomainParticipant* participant, fdds::Publisher* publisher, Layout layout,
                   const std::string& ros_namespace, const std::string& node_name)
    : participant_(participant),
      publisher_(publisher),
      layout_(layout),
      namespace_(ros_namespace),
      name_(ros_node_name(node_name)) {
  if (namespace_.empty() || namespace_[0] != '/')
    throw ConfigError("ros_namespace: must start with '/', got '" + namespace_ + "'");
  participant_guid_ = guid_bytes(participant_->guid());
  fdds::TypeSupport ts(layout_ == Layout::Humble
                           ? static_cast<fdds::TopicDataType*>(new rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_PubSubType())
                           : new rmw_dds_common::iron::dds_::ParticipantEntitiesInfo_PubSubType());
  ts->setName(kParticipantEntitiesInfoType);  // the Iron module is ours; the wire name is rmw's
  ts->auto_fill_type_information(false);      // ROS 2 matches by name; Cyclone 0.10 needs it off
  ts->auto_fill_type_object(false);
  if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK)
    throw ConfigError(std::string("cannot register ") + kParticipantEntitiesInfoType);
  topic_ = participant_->create_topic(kRosDiscoveryInfoTopic, kParticipantEntitiesInfoType, fdds::TOPIC_QOS_DEFAULT);
  if (!topic_) throw ConfigError(std::string("cannot create topic ") + kRosDiscoveryInfoTopic);
  writer_ = publisher_->create_datawriter_with_profile(topic_, kProfile);
  if (!writer_) {
    participant_->delete_topic(topic_);
    throw ConfigError(std::string(kRosDiscoveryInfoTopic) + ": no data_writer profile '" + kProfile + "' loaded");
  }
  std::lock_guard<std::mutex> lock(mutex_);
  publish_locked();
}

RosGraph::~RosGraph() {
  if (writer_) publisher_->delete_datawriter(writer_);
  if (topic_) participant_->delete_topic(topic_);
}

void RosGraph::add_writer(const Guid& writer_guid) {
  std::lock_guard<std::mutex> lock(mutex_);
  writers_.push_back(writer_guid);
  publish_locked();
}

void RosGraph::add_reader(const Guid& reader_guid) {
  std::lock_guard<std::mutex> lock(mutex_);
  readers_.push_back(reader_guid);
  publish_locked();
}

uint64_t RosGraph::published() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return published_;
}

void RosGraph::publish_locked() {
  bool ok = false;
  if (layout_ == Layout::Humble) {
    auto info = make_info<rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_>(participant_guid_, namespace_, name_,
                                                                                readers_, writers_);
    ok = writer_->write(&info);
  } else {
    auto info = make_info<rmw_dds_common::iron::dds_::ParticipantEntitiesInfo_>(participant_guid_, namespace_, name_,
                                                                                 readers_, writers_);
    ok = writer_->write(&info);
  }
  if (ok) ++published_;
}

}  // namespace vlrr::dds
