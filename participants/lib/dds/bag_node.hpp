// The DDS side of `vlrr bag` (and the Foxglove bridge's tap of the bus): raw readers that hand
// every discovered writer's topic to a bag::MessageSink (the bag::Recorder, the bridge), with QoS that matches what each writer offers, and raw writers that play a
// bag's topics with their recorded QoS, plus /clock during playback. The bag format and the
// record and play cores are participants/lib/bag (no DDS); the CLI parses flags and calls these.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "participants/lib/bag/metadata.hpp"
#include "participants/lib/bag/recorder.hpp"
#include "participants/lib/base/shutdown.hpp"
#include "participants/lib/dds/dds.hpp"

namespace vlrr::dds {

// Records topics of any type as raw CDR into a sink (each topic with its type, offered QoS and,
// for a type idl/ declares, its full message definition). The stack's latched topics
// (reliable, transient local) are subscribed at once; every other topic when poll() first
// sees its writer.
class BagRecorderNode {
 public:
  // all: every ROS topic on the bus, also those appearing later; else the ROS names in wanted.
  // `who` names the tap in what it prints on stderr.
  BagRecorderNode(Participant& p, Discovery& disc, bag::MessageSink& rec, bool all, std::set<std::string> wanted,
                  std::string who = "vlrr bag record");
  ~BagRecorderNode();  // takes what arrived since the last callback, then deletes the readers
  BagRecorderNode(const BagRecorderNode&) = delete;
  BagRecorderNode& operator=(const BagRecorderNode&) = delete;

  // One pass over the discovered writers: subscribes new topics, warns about later writers
  // that a topic's reader cannot hear. A topic whose reader cannot be made is named on
  // stderr and left out; the recording goes on.
  void poll();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Plays a bag's topics: one raw writer per topic, with the QoS the bag recorded for it.
class BagPlayerNode {
 public:
  explicit BagPlayerNode(Participant& p);
  ~BagPlayerNode();
  BagPlayerNode(const BagPlayerNode&) = delete;
  BagPlayerNode& operator=(const BagPlayerNode&) = delete;

  // A writer for the bag's topic number `index`.
  void add(std::size_t index, const bag::TopicInfo& t);
  // false: no writer for index, or DDS refused the sample.
  bool write(std::size_t index, const std::vector<uint8_t>& bytes);
  // Waits until every writer has a reader (or timeout_s passes); the topics still without.
  std::vector<std::string> wait_for_readers(double timeout_s, Shutdown& sd);
  void wait_for_acknowledgments(double timeout_s);

  // --clock: publishes /clock at hz from now on, starting at start_ns (see played()).
  void start_clock(double hz, int64_t start_ns, double rate);
  // The stamp of the message just played (for /clock; no-op without start_clock).
  void played(int64_t stamp_ns);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vlrr::dds
