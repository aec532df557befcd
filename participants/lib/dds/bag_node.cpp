#include "participants/lib/dds/bag_node.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <condition_variable>
#include <iostream>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "participants/lib/bag/qos_yaml.hpp"
#include "participants/lib/bag/reader.hpp"
#include "participants/lib/base/clock.hpp"
#include "participants/lib/base/idl_schema.hpp"
#include "participants/lib/base/ros_msg.hpp"
#include "participants/lib/base/topics.hpp"
#include "participants/lib/dds/raw_type.hpp"
#include "rosgraph_msgs/msg/ClockPubSubTypes.h"

namespace vlrr::dds {

namespace {

int64_t dds_time_ns(const eprosima::fastrtps::rtps::Time_t& t) {
  return static_cast<int64_t>(t.seconds()) * 1000000000LL + static_cast<int64_t>(t.nanosec());
}

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;

// ------------------------------------------------------------------ QoS mapping

Duration_t to_duration(int64_t ns) {
  if (bag::unlimited(ns)) return eprosima::fastrtps::c_TimeInfinite;
  return Duration_t(static_cast<int32_t>(ns / 1000000000LL), static_cast<uint32_t>(ns % 1000000000LL));
}

// The topics.xml profile closest to a reliability/durability pair: the base that the
// recorded (or matching) QoS is then laid over.
const char* base_profile(bool reliable, bool transient_local) {
  if (!reliable) return "best_effort";
  return transient_local ? "reliable_transient_local" : "reliable_volatile";
}

// The QoS a discovered writer offers, as rosbag2 records it. Discovery does not carry
// history and depth (ROS 2 writes 3 "unknown", 0); for a registry topic they are the
// registry profile's.
bag::QosProfile offered_qos(const DiscoveredWriter& w, const std::string& ros_name) {
  bag::QosProfile q;
  q.history = bag::History::Unknown;
  q.depth = 0;
  if (auto spec = topics::find(ros_name); spec && topics::dds_type_name(spec->ros_type) == w.type) {
    eprosima::fastrtps::PublisherAttributes attrs;
    using eprosima::fastrtps::xmlparser::XMLP_ret;
    if (eprosima::fastrtps::xmlparser::XMLProfileManager::fillPublisherAttributes(spec->profile, attrs, false) ==
        XMLP_ret::XML_OK) {
      const auto& h = attrs.topic.historyQos;
      q.history = h.kind == eprosima::fastrtps::KEEP_ALL_HISTORY_QOS ? bag::History::KeepAll : bag::History::KeepLast;
      q.depth = q.history == bag::History::KeepAll ? 0 : static_cast<uint32_t>(h.depth);
    }
  }
  q.reliability = w.reliable ? bag::Reliability::Reliable : bag::Reliability::BestEffort;
  q.durability = w.transient_local ? bag::Durability::TransientLocal : bag::Durability::Volatile;
  q.deadline_ns = w.deadline_ns < 0 ? bag::kInfinite : w.deadline_ns;
  q.lifespan_ns = bag::kInfinite;  // not in DiscoveredWriter; writers of the stack set none
  q.liveliness = static_cast<bag::Liveliness>(std::clamp(w.liveliness, 0, 2) + 1);
  q.liveliness_lease_ns = w.lease_ns < 0 ? bag::kInfinite : w.lease_ns;
  return q;
}

fdds::DataWriterQos writer_qos(fdds::Publisher* pub, const bag::QosProfile& q) {
  const bool reliable = q.reliability == bag::Reliability::Reliable;
  const bool transient = q.durability == bag::Durability::TransientLocal;
  fdds::DataWriterQos w = pub->get_default_datawriter_qos();
  pub->get_datawriter_qos_from_profile(base_profile(reliable, transient), w);
  w.reliability().kind = reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  w.durability().kind = transient ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  if (q.history == bag::History::KeepAll) {
    w.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  } else {
    w.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    w.history().depth = static_cast<int32_t>(std::max<uint32_t>(q.depth, 1));
    w.resource_limits().max_samples_per_instance = std::max(w.resource_limits().max_samples_per_instance, w.history().depth);
    w.resource_limits().max_samples = std::max(w.resource_limits().max_samples, w.history().depth);
  }
  w.deadline().period = to_duration(q.deadline_ns);
  w.lifespan().duration = to_duration(q.lifespan_ns);
  switch (q.liveliness) {
    case bag::Liveliness::ManualByNode: w.liveliness().kind = fdds::MANUAL_BY_PARTICIPANT_LIVELINESS_QOS; break;
    case bag::Liveliness::ManualByTopic: w.liveliness().kind = fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS; break;
    default: w.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS; break;
  }
  w.liveliness().lease_duration = to_duration(q.liveliness_lease_ns);
  w.liveliness().announcement_period =
      bag::unlimited(q.liveliness_lease_ns) ? eprosima::fastrtps::c_TimeInfinite : to_duration(q.liveliness_lease_ns / 2);
  return w;
}

// A reader that matches every writer seen: reliable / transient local only if all are,
// no deadline or liveliness demand, and a deep history so a burst is not overwritten.
fdds::DataReaderQos reader_qos(fdds::Subscriber* sub, bool reliable, bool transient) {
  fdds::DataReaderQos r = sub->get_default_datareader_qos();
  sub->get_datareader_qos_from_profile(base_profile(reliable, transient), r);
  r.reliability().kind = reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  r.durability().kind = transient ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  r.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  r.history().depth = 1000;
  r.resource_limits().max_samples_per_instance = 1000;
  r.resource_limits().max_samples = std::max(r.resource_limits().max_samples, 1000);
  r.deadline().period = eprosima::fastrtps::c_TimeInfinite;
  r.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  r.liveliness().lease_duration = eprosima::fastrtps::c_TimeInfinite;
  return r;
}

// A topic of a raw type support under `dds_type`, created once per participant.
fdds::Topic* raw_topic(fdds::DomainParticipant* p, const std::string& dds_name, const std::string& dds_type) {
  if (!p->find_type(dds_type)) {
    fdds::TypeSupport ts(new RawPubSubType(dds_type));
    // ROS 2 matches by type name; type information would break Cyclone DDS 0.10 (INTEROP.md).
    ts->auto_fill_type_information(false);
    ts->auto_fill_type_object(false);
    if (ts.register_type(p) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("cannot register type " + dds_type);
  }
  fdds::Topic* t = p->create_topic(dds_name, dds_type, fdds::TOPIC_QOS_DEFAULT);
  if (!t) throw std::runtime_error("cannot create topic " + dds_name + " of type " + dds_type);
  return t;
}

std::string ros_type_of(const std::string& dds_type) {
  const std::string t = topics::ros_type_name(dds_type);
  return t.empty() ? dds_type : t;
}

// ------------------------------------------------------------------ record


// ------------------------------------------------------------------ record

// The DDS side of the recorder: one raw reader per recorded topic.
class Subscriptions {
 public:
  Subscriptions(Participant& p, bag::MessageSink& rec, std::string who)
      : who_(std::move(who)), participant_(p.raw()), recorder_(rec) {
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (!subscriber_) throw std::runtime_error("cannot create a DDS subscriber");
  }
  ~Subscriptions() {
    for (auto& [name, s] : subs_) {
      s->reader->set_listener(nullptr);
      s->on_data_available(s->reader);  // what arrived since the last callback
      subscriber_->delete_datareader(s->reader);
      participant_->delete_topic(s->topic);
    }
    participant_->delete_subscriber(subscriber_);
  }
  Subscriptions(const Subscriptions&) = delete;
  Subscriptions& operator=(const Subscriptions&) = delete;

  bool has(const std::string& ros_name) const { return subs_.count(ros_name) > 0; }
  const std::string& who() const { return who_; }

  void subscribe(const std::string& ros_name, const std::vector<DiscoveredWriter>& writers) {
    const std::string dds_type = writers.front().type;
    bool reliable = true, transient = true;
    std::vector<bag::QosProfile> offers;
    for (const auto& w : writers) {
      if (w.type != dds_type) continue;  // one type per topic: the first writer's
      reliable = reliable && w.reliable;
      transient = transient && w.transient_local;
      offers.push_back(offered_qos(w, ros_name));
    }
    bag::TopicInfo info;
    info.name = ros_name;
    info.type = ros_type_of(dds_type);
    info.offered_qos_profiles = bag::qos_profiles_to_yaml(offers);
    info.message_definition = idl::known_definition(idl::Schema::builtin(), dds_type);  // MCAP schema
    auto s = std::make_unique<Sub>();
    s->recorder = &recorder_;
    s->index = recorder_.add_topic(info);
    s->reliable = reliable;
    s->transient_local = transient;
    s->start_ns = start_ns_;
    s->type = dds_type;
    s->topic = raw_topic(participant_, topics::dds_topic_name(ros_name), dds_type);
    s->reader = subscriber_->create_datareader(s->topic, reader_qos(subscriber_, reliable, transient), s.get());
    if (!s->reader) throw std::runtime_error("cannot create a reader of " + ros_name);
    std::cerr << who_ << ": subscribed to " << ros_name << " [" << info.type << "] "
              << (reliable ? "reliable" : "best effort") << (transient ? ", transient local" : "") << std::endl;
    subs_.emplace(ros_name, std::move(s));
  }

  // A writer that this topic's reader cannot hear (it came later, with weaker QoS).
  void check(const std::string& ros_name, const DiscoveredWriter& w) {
    auto& s = *subs_.at(ros_name);
    if (!s.warned.insert(w.guid).second) return;
    if (w.type != s.type || (s.reliable && !w.reliable) || (s.transient_local && !w.transient_local))
      std::cerr << who_ << ": warning: a later writer of " << ros_name << " (" << ros_type_of(w.type) << ", "
                << (w.reliable ? "reliable" : "best effort") << (w.transient_local ? ", transient local" : "")
                << ") does not match the subscription; its samples are not recorded" << std::endl;
  }

 private:
  struct Sub : fdds::DataReaderListener {
    bag::MessageSink* recorder = nullptr;
    std::size_t index = 0;
    bool reliable = false, transient_local = false;
    int64_t start_ns = 0;  // when the recording began (system clock)
    static constexpr int64_t kLateSampleNs = 50'000'000;
    std::string type;
    fdds::Topic* topic = nullptr;
    fdds::DataReader* reader = nullptr;
    std::set<std::array<uint8_t, 16>> warned;

    void on_data_available(fdds::DataReader* r) override {
      RawSample sample;
      fdds::SampleInfo info;
      while (r->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        int64_t t = dds_time_ns(info.reception_timestamp);
        if (t <= 0) t = SystemClock().now_ns();
        // A latched (transient-local) sample that arrived late because discovery was still
        // under way is stamped when it was written, if that was during the recording: a
        // replay then hands it over when the live readers had it. (Discovery between a
        // recorder and a participant that starts later can take a builtin heartbeat, 3 s;
        // the plan reached the bag 3.3 s after the NMPC had it.) Older samples, written
        // before the recording began, keep their arrival time, as rosbag2 stamps them.
        if (transient_local) {
          const int64_t src = dds_time_ns(info.source_timestamp);
          if (src >= start_ns && src < t - kLateSampleNs) t = src;
        }
        recorder->push(index, t, std::move(sample.bytes));
        sample.bytes = {};
      }
    }
  };

  std::string who_;  // names this tap in its messages ("vlrr bag record")
  fdds::DomainParticipant* participant_;
  bag::MessageSink& recorder_;
  int64_t start_ns_ = SystemClock().now_ns();
  fdds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, std::unique_ptr<Sub>> subs_;
};

}  // namespace

struct BagRecorderNode::Impl {
  Impl(Participant& p, Discovery& d, bag::MessageSink& rec, bool a, std::set<std::string> w, std::string who)
      : disc(d), all(a), wanted(std::move(w)), subs(p, rec, std::move(who)) {}
  Discovery& disc;
  bool all;
  std::set<std::string> wanted;
  std::set<std::string> failed;  // topics whose reader could not be made
  Subscriptions subs;

  void subscribe(const std::string& ros, const std::vector<DiscoveredWriter>& writers) {
    try {
      subs.subscribe(ros, writers);
    } catch (const std::exception& e) {  // one odd topic does not end the recording
      std::cerr << subs.who() << ": warning: not taking " << ros << ": " << e.what() << std::endl;
      failed.insert(ros);
    }
  }
};

BagRecorderNode::BagRecorderNode(Participant& p, Discovery& disc, bag::MessageSink& rec, bool all,
                                 std::set<std::string> wanted, std::string who)
    : impl_(std::make_unique<Impl>(p, disc, rec, all, std::move(wanted), std::move(who))) {
  // The stack's latched topics (reliable, transient local: request, plan, markers, safety
  // status, static TF) are subscribed now, not when their writer is discovered: a plan
  // written while discovery is still under way (perception answers in 0.3 s) otherwise
  // reaches the bag seconds late, stamped at its arrival, and a replay of the bag hands
  // it to the NMPC that late (measured: 3.3 s after the live NMPC had it).
  for (const topics::TopicSpec& spec : topics::all()) {
    if (spec.profile != "reliable_transient_local" || (!impl_->all && !impl_->wanted.count(spec.ros_name))) continue;
    DiscoveredWriter w;
    w.topic = topics::dds_topic_name(spec.ros_name);
    w.type = topics::dds_type_name(spec.ros_type);
    w.reliable = true;
    w.transient_local = true;
    impl_->subscribe(spec.ros_name, {w});
  }
}

BagRecorderNode::~BagRecorderNode() = default;

void BagRecorderNode::poll() {
  std::map<std::string, std::vector<DiscoveredWriter>> by_topic;
  for (const auto& w : impl_->disc.writers()) {
    const std::string ros = topics::ros_topic_name(w.topic);
    if (ros.empty() || (!impl_->all && !impl_->wanted.count(ros))) continue;  // not a ROS topic, or not asked for
    by_topic[ros].push_back(w);
  }
  for (const auto& [ros, writers] : by_topic) {
    if (impl_->subs.has(ros)) {
      for (const auto& w : writers) impl_->subs.check(ros, w);
    } else if (!impl_->failed.count(ros)) {
      impl_->subscribe(ros, writers);
    }
  }
}

// ------------------------------------------------------------------ play

namespace {

// --clock: /clock carrying the bag's time, as `ros2 bag play --clock` does, for
// participants run with --use-sim-time: the first played stamp until playback starts, then
// the stamp of the last message played plus the time since, times the rate (so it follows
// --loop restarts by itself).
class ClockPublisher {
 public:
  ClockPublisher(Participant& p, double hz, int64_t start_ns, double rate)
      : writer_(p.writer<rosgraph_msgs::msg::dds_::Clock_PubSubType>(topics::clock())),
        period_(1.0 / hz),
        rate_(rate),
        stamp_ns_(start_ns) {
    thread_ = std::thread([this] { loop(); });
  }
  ~ClockPublisher() {
    {
      std::lock_guard<std::mutex> l(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  ClockPublisher(const ClockPublisher&) = delete;
  ClockPublisher& operator=(const ClockPublisher&) = delete;

  void played(int64_t stamp_ns) {
    std::lock_guard<std::mutex> l(mutex_);
    stamp_ns_ = stamp_ns;
    at_ = std::chrono::steady_clock::now();
    running_ = true;
  }

 private:
  void loop() {
    std::unique_lock<std::mutex> l(mutex_);
    auto next = std::chrono::steady_clock::now();
    while (!stop_) {
      const auto now = std::chrono::steady_clock::now();
      int64_t t = stamp_ns_;
      if (running_) t += static_cast<int64_t>(rate_ * std::chrono::duration<double, std::nano>(now - at_).count());
      rosgraph_msgs::msg::dds_::Clock_ m;
      m.clock().sec(static_cast<int32_t>(t / 1'000'000'000LL));
      m.clock().nanosec(static_cast<uint32_t>(t % 1'000'000'000LL));
      writer_.write(m);
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(period_));
      cv_.wait_until(l, next, [this] { return stop_; });
    }
  }

  Writer<rosgraph_msgs::msg::dds_::Clock_>& writer_;
  const double period_, rate_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false, running_ = false;
  int64_t stamp_ns_;
  std::chrono::steady_clock::time_point at_;
  std::thread thread_;
};

// The DDS side of the player: one raw writer per played topic, with its recorded QoS.
class Publications {
 public:
  explicit Publications(Participant& p) : participant_(p.raw()) {
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    if (!publisher_) throw std::runtime_error("cannot create a DDS publisher");
  }
  ~Publications() {
    for (auto& w : writers_) {
      if (!w.writer) continue;
      publisher_->delete_datawriter(w.writer);
      participant_->delete_topic(w.topic);
    }
    participant_->delete_publisher(publisher_);
  }
  Publications(const Publications&) = delete;
  Publications& operator=(const Publications&) = delete;

  void add(std::size_t index, const bag::TopicInfo& t) {
    if (writers_.size() <= index) writers_.resize(index + 1);
    std::vector<bag::QosProfile> offers;
    try {
      offers = bag::qos_profiles_from_yaml(t.offered_qos_profiles);
    } catch (const bag::QosYamlError& e) {
      std::cerr << "vlrr bag play: " << t.name << ": " << e.what() << "; playing with reliable, volatile" << std::endl;
    }
    const bag::QosProfile q = bag::playback_qos(offers);
    std::string name = t.name.empty() || t.name[0] != '/' ? "/" + t.name : t.name;
    const std::string dds_type = topics::dds_type_name(bag::canonical_type(t.type));
    Entry& e = writers_[index];
    e.topic = raw_topic(participant_, topics::dds_topic_name(name), dds_type);
    e.writer = publisher_->create_datawriter(e.topic, writer_qos(publisher_, q));
    if (!e.writer) throw std::runtime_error("cannot create a writer of " + name + " with its recorded QoS");
    e.reliable = q.reliability == bag::Reliability::Reliable;
    e.name = name;
  }

  bool write(std::size_t index, const std::vector<uint8_t>& bytes) {
    if (index >= writers_.size() || !writers_[index].writer) return false;
    sample_.bytes = bytes;
    return writers_[index].writer->write(&sample_);
  }

  // Waits until every writer has a reader (or timeout_s passes); the topics still without.
  std::vector<std::string> wait_for_readers(double timeout_s, Shutdown& sd) {
    const double end = monotonic_s() + timeout_s;
    for (;;) {
      std::vector<std::string> missing;
      for (const auto& w : writers_) {
        if (!w.writer) continue;
        fdds::PublicationMatchedStatus s;
        w.writer->get_publication_matched_status(s);
        if (s.current_count < 1) missing.push_back(w.name);
      }
      if (missing.empty() || monotonic_s() >= end || sd.wait_for(0.02)) return missing;
    }
  }

  void wait_for_acknowledgments(double timeout_s) {
    for (const auto& w : writers_)
      if (w.writer && w.reliable) w.writer->wait_for_acknowledgments(to_duration(static_cast<int64_t>(timeout_s * 1e9)));
  }

 private:
  struct Entry {
    fdds::Topic* topic = nullptr;
    fdds::DataWriter* writer = nullptr;
    bool reliable = false;
    std::string name;
  };
  fdds::DomainParticipant* participant_;
  fdds::Publisher* publisher_ = nullptr;
  std::vector<Entry> writers_;
  RawSample sample_;
};

}  // namespace

struct BagPlayerNode::Impl {
  explicit Impl(Participant& p) : participant(p), pubs(p) {}
  Participant& participant;
  Publications pubs;
  std::unique_ptr<ClockPublisher> clock;
};

BagPlayerNode::BagPlayerNode(Participant& p) : impl_(std::make_unique<Impl>(p)) {}
BagPlayerNode::~BagPlayerNode() = default;

void BagPlayerNode::add(std::size_t index, const bag::TopicInfo& t) { impl_->pubs.add(index, t); }
bool BagPlayerNode::write(std::size_t index, const std::vector<uint8_t>& bytes) { return impl_->pubs.write(index, bytes); }
std::vector<std::string> BagPlayerNode::wait_for_readers(double timeout_s, Shutdown& sd) {
  return impl_->pubs.wait_for_readers(timeout_s, sd);
}
void BagPlayerNode::wait_for_acknowledgments(double timeout_s) { impl_->pubs.wait_for_acknowledgments(timeout_s); }

void BagPlayerNode::start_clock(double hz, int64_t start_ns, double rate) {
  impl_->clock = std::make_unique<ClockPublisher>(impl_->participant, hz, start_ns, rate);
}
void BagPlayerNode::played(int64_t stamp_ns) {
  if (impl_->clock) impl_->clock->played(stamp_ns);
}

}  // namespace vlrr::dds
