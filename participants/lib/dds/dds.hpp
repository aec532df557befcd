// The DDS side of the participant runtime: one DomainParticipant per process, created
// from a QoS profile file, and typed writers and readers created from the topic
// registry by profile name (QoS is never set in code).
//
//   dds::Participant p("nmpc", opts);
//   auto& w = p.writer<vlrr_msgs::msg::dds_::MotorCommand_PubSubType>(topics::control_proposed());
//   p.reader<nav_msgs::msg::dds_::Odometry_PubSubType>(topics::odom(), [](const auto& odom, const dds::SampleMeta&) {...});
//
// Reader callbacks run on Fast DDS's listener thread: keep them short (copy, notify).
#pragma once

#include <fastdds/dds/core/status/DeadlineMissedStatus.hpp>
#include <fastdds/dds/core/status/LivelinessChangedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "participants/lib/dds/raw_type.hpp"
#include "participants/lib/base/topics.hpp"

namespace vlrr::dds {

namespace fdds = eprosima::fastdds::dds;

struct QosOptions {
  std::string qos_file;       // participant profile file; empty: $FASTRTPS_DEFAULT_PROFILES_FILE, else qos/default.xml
  std::optional<int> domain;  // empty: $ROS_DOMAIN_ID, else 0
  // DDS-Security: an SROS2-layout keystore and the enclave in it whose identity and
  // permissions this participant uses. Empty keystore: $ROS_SECURITY_KEYSTORE when
  // $ROS_SECURITY_ENABLE is "true", else security off. Empty enclave:
  // $ROS_SECURITY_ENCLAVE_OVERRIDE, else "/vlrr/<node name>".
  std::string keystore;
  std::string enclave;
  // The ROS 2 graph (ros_discovery_info): the node's namespace, and the Gid layout of
  // rmw_dds_common: "humble" (24-byte Gid), "iron" (16-byte, Iron and later) or "off".
  std::string ros_namespace = "/vlrr";
  std::string ros_graph = "humble";
};

// The folder holding topics.xml and the participant profile files: $VLRR_QOS_DIR, else
// the source tree's qos/.
std::string qos_dir();
// The domain id from $ROS_DOMAIN_ID (0 when unset); a malformed value is a ConfigError.
int domain_from_env();
// Loads a Fast DDS XML profile file; false (and a log line) when it does not parse.
bool load_profiles(const std::string& path);

// Loads topics.xml and `participant_file` and lists what is wrong: a file that does not
// parse, no vlrr_participant profile, a registry profile with no data_writer or
// data_reader. Empty when all is well. One participant file per process (profile names
// are process-wide in Fast DDS).
std::vector<std::string> check_profiles(const std::string& participant_file);

// What a reader knows about a sample besides its data.
struct SampleMeta {
  int64_t source_time_ns = 0;     // writer's stamp
  int64_t reception_time_ns = 0;  // when it arrived here
  std::array<uint8_t, 16> writer_guid{};
};

// Events on a reader beyond data: missed deadline and writer liveliness.
struct ReaderEvents {
  std::function<void(const fdds::RequestedDeadlineMissedStatus&)> deadline_missed;
  std::function<void(const fdds::LivelinessChangedStatus&)> liveliness_changed;
};

class Participant;
class RosGraph;  // participants/lib/dds/ros_graph.hpp

class WriterBase {
 public:
  virtual ~WriterBase() = default;
  fdds::DataWriter* raw() const { return writer_; }
  const topics::TopicSpec& spec() const { return spec_; }
  // Readers matched right now.
  int matched() const;
  // Blocks until at least n readers matched or timeout_s passes.
  bool wait_for_matched(int n, double timeout_s) const;
  // Blocks until every matched reliable reader acknowledged every sample written, or
  // timeout_s passes; false on the timeout.
  bool wait_for_acknowledgments(double timeout_s) const;

 protected:
  WriterBase(fdds::DataWriter* w, topics::TopicSpec spec) : writer_(w), spec_(std::move(spec)) {}
  fdds::DataWriter* writer_;
  topics::TopicSpec spec_;
  friend class Participant;
};

template <class T>
class Writer final : public WriterBase {
 public:
  // False when DDS refused the sample (never throws; the control loop keeps going).
  bool write(const T& sample) { return writer_->write(const_cast<T*>(&sample)); }

 private:
  using WriterBase::WriterBase;
  friend class Participant;
};

class ReaderBase : public fdds::DataReaderListener {
 public:
  ~ReaderBase() override = default;
  fdds::DataReader* raw() const { return reader_; }
  const topics::TopicSpec& spec() const { return spec_; }
  int matched() const;
  bool wait_for_matched(int n, double timeout_s) const;
  uint64_t received() const { return received_.load(); }

  void on_requested_deadline_missed(fdds::DataReader*, const fdds::RequestedDeadlineMissedStatus& s) override {
    if (events_.deadline_missed) events_.deadline_missed(s);
  }
  void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& s) override {
    if (events_.liveliness_changed) events_.liveliness_changed(s);
  }

 protected:
  static SampleMeta meta_of(const fdds::SampleInfo& info);
  fdds::DataReader* reader_ = nullptr;
  topics::TopicSpec spec_;
  ReaderEvents events_;
  std::atomic<uint64_t> received_{0};
  friend class Participant;
};

template <class T>
class Reader final : public ReaderBase {
 public:
  using Callback = std::function<void(const T&, const SampleMeta&)>;
  void on_data_available(fdds::DataReader* r) override {
    fdds::SampleInfo info;
    while (r->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      received_.fetch_add(1);
      if (callback_) callback_(sample_, meta_of(info));
    }
  }

 private:
  Callback callback_;
  T sample_;  // reused: no allocation per sample once sized
  friend class Participant;
};

// What discovery tells about one remote writer: enough to subscribe to it with matching
// QoS (topic echo, bag record) and to print the table of a wire capture.
struct DiscoveredWriter {
  std::string topic;  // DDS name ("rt/vlrr/odom")
  std::string type;   // DDS type name ("nav_msgs::msg::dds_::Odometry_")
  bool reliable = false;
  bool transient_local = false;
  int64_t deadline_ns = -1;        // -1: infinite
  int liveliness = 0;              // 0 automatic, 1 manual by participant, 2 manual by topic
  int64_t lease_ns = -1;           // -1: infinite
  std::array<uint8_t, 16> guid{};
};

// Collects the writers that discovery reports (thread-safe).
class Discovery : public fdds::DomainParticipantListener {
 public:
  void on_publisher_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;
  std::vector<DiscoveredWriter> writers() const;
  // Writers of one DDS topic name.
  std::vector<DiscoveredWriter> writers_of(const std::string& dds_topic) const;

 private:
  mutable std::mutex mutex_;
  std::map<std::array<uint8_t, 16>, DiscoveredWriter> writers_;
};

class Participant {
 public:
  // Loads qos/topics.xml and the participant profile file, joins the domain as `node_name`.
  // Throws ConfigError when a profile file is missing or malformed or the domain is bad.
  // `discovery`, when given, hears of every remote writer from the start.
  Participant(const std::string& node_name, const QosOptions& options, Discovery* discovery = nullptr);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  const std::string& name() const { return name_; }
  int domain() const { return domain_; }
  fdds::DomainParticipant* raw() const { return participant_; }

  // A writer of the registry topic `spec`, of type PST (a fastddsgen PubSubType or a raw
  // type support), with the data_writer profile the registry names. Owned by the participant.
  template <class PST>
  Writer<typename PST::type>& writer(const topics::TopicSpec& spec) {
    auto* w = new Writer<typename PST::type>(create_writer(spec, std::make_unique<PST>()), spec);
    writers_.emplace_back(w);
    return *w;
  }

  template <class PST>
  Reader<typename PST::type>& reader(const topics::TopicSpec& spec, typename Reader<typename PST::type>::Callback cb,
                                     ReaderEvents events = {}) {
    return reader_with<typename PST::type>(spec, std::make_unique<PST>(), std::move(cb), std::move(events));
  }

  // Serialized bytes of any type, under the registry's (or discovery's) type name.
  Writer<RawSample>& raw_writer(const topics::TopicSpec& spec) {
    auto* w = new Writer<RawSample>(
        create_writer(spec, std::make_unique<RawPubSubType>(topics::dds_type_name(spec.ros_type))), spec);
    writers_.emplace_back(w);
    return *w;
  }
  Reader<RawSample>& raw_reader(const topics::TopicSpec& spec, Reader<RawSample>::Callback cb,
                                ReaderEvents events = {}) {
    return reader_with<RawSample>(spec, std::make_unique<RawPubSubType>(topics::dds_type_name(spec.ros_type)), std::move(cb),
                       std::move(events));
  }

  // The same with a type support object made at run time.
  fdds::DataWriter* create_writer(const topics::TopicSpec& spec, std::unique_ptr<fdds::TopicDataType> type);
  fdds::DataReader* create_reader(const topics::TopicSpec& spec, std::unique_ptr<fdds::TopicDataType> type,
                                  fdds::DataReaderListener* listener);

 private:
  template <class T>
  Reader<T>& reader_with(const topics::TopicSpec& spec, std::unique_ptr<fdds::TopicDataType> type,
                         typename Reader<T>::Callback cb, ReaderEvents events) {
    auto* r = new Reader<T>();
    r->callback_ = std::move(cb);
    r->events_ = std::move(events);
    r->spec_ = spec;
    readers_.emplace_back(r);
    r->reader_ = create_reader(spec, std::move(type), r);
    return *r;
  }
  fdds::Topic* topic_for(const topics::TopicSpec& spec, std::unique_ptr<fdds::TopicDataType> type);

  std::string name_;
  int domain_ = 0;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, fdds::Topic*> topics_;
  std::vector<std::unique_ptr<WriterBase>> writers_;
  std::vector<std::unique_ptr<ReaderBase>> readers_;
  std::shared_ptr<RosGraph> graph_;  // ros_discovery_info publisher; null when off
};

}  // namespace vlrr::dds
