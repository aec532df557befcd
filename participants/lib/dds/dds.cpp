#include "participants/lib/dds/dds.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include <spdlog/spdlog.h>

#include <chrono>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <thread>

#include "participants/lib/base/config.hpp"
#include "participants/lib/dds/ros_graph.hpp"
#include "participants/lib/dds/security.hpp"

#ifndef VLRR_SOURCE_QOS_DIR
#define VLRR_SOURCE_QOS_DIR "qos"
#endif

namespace vlrr::dds {

namespace {

constexpr const char* kParticipantProfile = "vlrr_participant";

bool file_exists(const std::string& p) { return std::ifstream(p).good(); }

int64_t to_ns(const eprosima::fastrtps::rtps::Time_t& t) {
  return static_cast<int64_t>(t.seconds()) * 1000000000LL + static_cast<int64_t>(t.nanosec());
}

bool wait_until(const std::function<bool()>& pred, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!pred()) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

// Profiles are process-wide in Fast DDS: load each file once.
std::mutex g_profiles_mutex;
std::map<std::string, bool> g_loaded;

}  // namespace

std::string qos_dir() {
  if (const char* d = std::getenv("VLRR_QOS_DIR"); d && *d) return d;
  return VLRR_SOURCE_QOS_DIR;
}

int domain_from_env() {
  const char* v = std::getenv("ROS_DOMAIN_ID");
  if (!v || !*v) return 0;
  char* end = nullptr;
  const long d = std::strtol(v, &end, 10);
  if (*end != '\0' || d < 0 || d > 232)
    throw ConfigError(std::string("ROS_DOMAIN_ID: must be an integer from 0 to 232, got '") + v + "'");
  return static_cast<int>(d);
}

bool load_profiles(const std::string& given) {
  // One file under two spellings is still one file: key by the canonical path.
  char buf[PATH_MAX];
  const std::string path = realpath(given.c_str(), buf) ? std::string(buf) : given;
  std::lock_guard<std::mutex> lock(g_profiles_mutex);
  auto it = g_loaded.find(path);
  if (it != g_loaded.end()) return it->second;
  const bool ok = file_exists(path) && fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) ==
                                           ReturnCode_t::RETCODE_OK;
  g_loaded[path] = ok;
  return ok;
}

std::vector<std::string> check_profiles(const std::string& participant_file) {
  using eprosima::fastrtps::xmlparser::XMLP_ret;
  using eprosima::fastrtps::xmlparser::XMLProfileManager;
  std::vector<std::string> problems;
  const std::string topics_xml = qos_dir() + "/topics.xml";
  if (!load_profiles(topics_xml)) problems.push_back(topics_xml + ": does not load");
  if (!load_profiles(participant_file)) {
    problems.push_back(participant_file + ": does not load (missing file or malformed XML)");
    return problems;
  }
  eprosima::fastrtps::ParticipantAttributes pa;
  if (XMLProfileManager::fillParticipantAttributes(kParticipantProfile, pa, false) != XMLP_ret::XML_OK)
    problems.push_back(participant_file + ": no participant profile '" + std::string(kParticipantProfile) + "'");
  for (const auto& profile : topics::profiles()) {
    eprosima::fastrtps::PublisherAttributes w;
    eprosima::fastrtps::SubscriberAttributes r;
    if (XMLProfileManager::fillPublisherAttributes(profile, w, false) != XMLP_ret::XML_OK)
      problems.push_back(topics_xml + ": no data_writer profile '" + profile + "'");
    if (XMLProfileManager::fillSubscriberAttributes(profile, r, false) != XMLP_ret::XML_OK)
      problems.push_back(topics_xml + ": no data_reader profile '" + profile + "'");
  }
  return problems;
}

int WriterBase::matched() const {
  fdds::PublicationMatchedStatus s;
  writer_->get_publication_matched_status(s);
  return s.current_count;
}

bool WriterBase::wait_for_matched(int n, double timeout_s) const {
  return wait_until([&] { return matched() >= n; }, timeout_s);
}

bool WriterBase::wait_for_acknowledgments(double timeout_s) const {
  const auto ns = static_cast<int64_t>(std::max(0.0, timeout_s) * 1e9);
  const eprosima::fastrtps::Duration_t d(static_cast<int32_t>(ns / 1000000000), static_cast<uint32_t>(ns % 1000000000));
  return writer_->wait_for_acknowledgments(d) == ReturnCode_t::RETCODE_OK;
}

int ReaderBase::matched() const {
  fdds::SubscriptionMatchedStatus s;
  reader_->get_subscription_matched_status(s);
  return s.current_count;
}

bool ReaderBase::wait_for_matched(int n, double timeout_s) const {
  return wait_until([&] { return matched() >= n; }, timeout_s);
}

SampleMeta ReaderBase::meta_of(const fdds::SampleInfo& info) {
  SampleMeta m;
  m.source_time_ns = to_ns(info.source_timestamp);
  m.reception_time_ns = to_ns(info.reception_timestamp);
  std::memcpy(m.writer_guid.data(), info.sample_identity.writer_guid().guidPrefix.value, 12);
  std::memcpy(m.writer_guid.data() + 12, info.sample_identity.writer_guid().entityId.value, 4);
  return m;
}

void Discovery::on_publisher_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) {
  using Status = eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERY_STATUS;
  std::array<uint8_t, 16> guid{};
  std::memcpy(guid.data(), info.info.guid().guidPrefix.value, 12);
  std::memcpy(guid.data() + 12, info.info.guid().entityId.value, 4);
  std::lock_guard<std::mutex> lock(mutex_);
  if (info.status == Status::REMOVED_WRITER) {
    writers_.erase(guid);
    return;
  }
  DiscoveredWriter w;
  w.topic = info.info.topicName().to_string();
  w.type = info.info.typeName().to_string();
  const auto& q = info.info.m_qos;
  w.reliable = q.m_reliability.kind == eprosima::fastrtps::RELIABLE_RELIABILITY_QOS;
  w.transient_local = q.m_durability.kind != eprosima::fastrtps::VOLATILE_DURABILITY_QOS;
  auto dur_ns = [](const eprosima::fastrtps::Duration_t& d) -> int64_t {
    if (d == eprosima::fastrtps::c_TimeInfinite) return -1;
    return static_cast<int64_t>(d.seconds) * 1000000000LL + d.nanosec;
  };
  w.deadline_ns = dur_ns(q.m_deadline.period);
  w.liveliness = static_cast<int>(q.m_liveliness.kind);
  w.lease_ns = dur_ns(q.m_liveliness.lease_duration);
  w.guid = guid;
  writers_[guid] = w;
}

std::vector<DiscoveredWriter> Discovery::writers() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<DiscoveredWriter> out;
  for (const auto& kv : writers_) out.push_back(kv.second);
  return out;
}

std::vector<DiscoveredWriter> Discovery::writers_of(const std::string& dds_topic) const {
  std::vector<DiscoveredWriter> out;
  for (const auto& w : writers())
    if (w.topic == dds_topic) out.push_back(w);
  return out;
}

Participant::Participant(const std::string& node_name, const QosOptions& options, Discovery* discovery)
    : name_(node_name) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  const std::string topics_xml = qos_dir() + "/topics.xml";
  if (!load_profiles(topics_xml))
    throw ConfigError(topics_xml + ": cannot load the topic QoS profiles (missing or malformed XML)");

  std::string qos_file = options.qos_file;
  if (qos_file.empty()) {
    const char* env = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE");
    // Fast DDS loads that file by itself; use its vlrr_participant profile when it has one.
    if (!(env && *env)) qos_file = qos_dir() + "/default.xml";
  }
  if (!qos_file.empty() && !load_profiles(qos_file))
    throw ConfigError(qos_file + ": cannot load the participant QoS profile file (missing or malformed XML)");

  domain_ = options.domain ? *options.domain : domain_from_env();
  if (domain_ < 0 || domain_ > 232) throw ConfigError("domain id must be from 0 to 232, got " + std::to_string(domain_));

  fdds::DomainParticipantQos pqos = factory->get_default_participant_qos();
  if (factory->get_participant_qos_from_profile(kParticipantProfile, pqos) != ReturnCode_t::RETCODE_OK)
    spdlog::warn("no participant profile '{}' loaded; using Fast DDS defaults", kParticipantProfile);
  pqos.name(node_name);
  const auto security = security_config(options, node_name);
  pqos.user_data().data_vec(ros_user_data(security ? security->enclave : ""));  // as rmw sets it
  apply_security(options, node_name, pqos);  // DDS-Security from the keystore, when on
  // Discovery callbacks do not depend on the mask; with data statuses on, Fast DDS 2.9 crashes
  // in DataWriterImpl::deadline_missed() when it hands a missed deadline to this listener.
  const fdds::StatusMask mask = fdds::StatusMask::none();
  participant_ = factory->create_participant(domain_, pqos, discovery, mask);
  if (!participant_) throw ConfigError("cannot create a DDS participant on domain " + std::to_string(domain_));
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) throw ConfigError("cannot create a DDS publisher or subscriber");
  if (options.ros_graph != "off")  // ros_discovery_info: this participant as a ROS 2 node
    graph_ = std::make_shared<RosGraph>(participant_, publisher_, RosGraph::layout_of(options.ros_graph),
                                        options.ros_namespace, node_name);
}

Participant::~Participant() {
  if (!participant_) return;
  graph_.reset();
  for (auto& r : readers_) {
    if (r->reader_) {
      r->reader_->set_listener(nullptr);
      subscriber_->delete_datareader(r->reader_);
    }
  }
  for (auto& w : writers_) publisher_->delete_datawriter(w->writer_);
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  readers_.clear();
  writers_.clear();
}

fdds::Topic* Participant::topic_for(const topics::TopicSpec& spec, std::unique_ptr<fdds::TopicDataType> type) {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::string dds_name = topics::dds_topic_name(spec.ros_name);
  const std::string want_type = topics::dds_type_name(spec.ros_type);
  if (type->getName() != want_type)
    throw std::logic_error("topic " + spec.ros_name + ": type support registers '" + type->getName() +
                           "' but the registry says '" + want_type + "'");
  auto it = topics_.find(dds_name);
  if (it != topics_.end()) return it->second;
  fdds::TypeSupport ts(type.release());
  // ROS 2 matches by type name; type information would break Cyclone DDS 0.10 (INTEROP.md).
  ts->auto_fill_type_information(false);
  ts->auto_fill_type_object(false);
  if (!participant_->find_type(want_type)) ts.register_type(participant_);
  fdds::Topic* topic = participant_->create_topic(dds_name, want_type, fdds::TOPIC_QOS_DEFAULT);
  if (!topic) throw ConfigError("cannot create topic " + dds_name);
  topics_[dds_name] = topic;
  return topic;
}

fdds::DataWriter* Participant::create_writer(const topics::TopicSpec& spec, std::unique_ptr<fdds::TopicDataType> type) {
  fdds::Topic* topic = topic_for(spec, std::move(type));
  fdds::DataWriter* w = publisher_->create_datawriter_with_profile(topic, spec.profile);
  if (!w)
    throw ConfigError("topic " + spec.ros_name + ": cannot create a writer (no data_writer profile '" + spec.profile +
                      "' loaded, or the DDS-Security permissions of this enclave deny it)");
  if (graph_) graph_->add_writer(guid_bytes(w->guid()));
  return w;
}

fdds::DataReader* Participant::create_reader(const topics::TopicSpec& spec, std::unique_ptr<fdds::TopicDataType> type,
                                             fdds::DataReaderListener* listener) {
  fdds::Topic* topic = topic_for(spec, std::move(type));
  fdds::DataReader* r = subscriber_->create_datareader_with_profile(topic, spec.profile, listener);
  if (!r)
    throw ConfigError("topic " + spec.ros_name + ": cannot create a reader (no data_reader profile '" + spec.profile +
                      "' loaded, or the DDS-Security permissions of this enclave deny it)");
  if (graph_) graph_->add_reader(guid_bytes(r->guid()));
  return r;
}

}  // namespace vlrr::dds
