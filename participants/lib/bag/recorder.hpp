// The core of `vlrr bag record`, without DDS: callers on any thread (DDS listener threads)
// hand over serialized messages; one writer thread stores them in the bag. A callback
// never waits for the disk: it appends to a queue and returns. The writer thread takes the
// queue every 20 ms (sooner on a backlog of 500): no thread wake-up per message.
//
//   Recorder rec(options);                       // creates the bag (throws naming the path)
//   auto i = rec.add_topic({"/vlrr/odom", "nav_msgs/msg/Odometry", "cdr", qos_yaml});
//   rec.push(i, receive_time_ns, std::move(bytes));   // from any thread
//   rec.stop();                                  // stores all queued, writes the metadata
//
// Invariants: every message pushed before stop() began is stored, in push order, unless the
// queue held max_queue messages (then it is counted in dropped) or the writer failed (the
// error is kept, later pushes are dropped, stop() rethrows it).
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "participants/lib/bag/writer.hpp"

namespace vlrr::bag {

// Where a tap of the bus (dds::BagRecorderNode) hands each topic and message: the bag
// Recorder, or the Foxglove bridge. Both methods are called from DDS listener threads and
// must not block.
class MessageSink {
 public:
  virtual ~MessageSink() = default;
  // The index for push(); a name already added returns its index.
  virtual std::size_t add_topic(const TopicInfo& topic) = 0;
  // False when the message was dropped.
  virtual bool push(std::size_t topic, int64_t timestamp_ns, std::vector<uint8_t> data) = 0;
};

struct RecorderStats {
  uint64_t received = 0;  // pushed
  uint64_t written = 0;   // stored in the bag
  uint64_t dropped = 0;   // queue full or writer failed
  std::size_t queue_high_water = 0;
};

class Recorder : public MessageSink {
 public:
  explicit Recorder(WriterOptions options, std::size_t max_queue = 200000);
  // stop(), errors swallowed.
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Thread-safe. The index for push(); a name already added returns its index.
  std::size_t add_topic(const TopicInfo& topic) override;
  // Thread-safe, never blocks on the disk. False when the message was dropped.
  bool push(std::size_t topic, int64_t timestamp_ns, std::vector<uint8_t> data) override;
  // Stores what is queued, closes the bag. Idempotent; rethrows the writer's error.
  void stop();

  // Non-empty once the writer failed (disk full, ...): the message names the file.
  std::string error() const;
  RecorderStats stats() const;
  // The bag's metadata (final after stop()).
  BagMetadata metadata() const;
  const std::string& uri() const { return uri_; }

 private:
  struct Item {
    bool is_topic = false;
    TopicInfo topic;  // is_topic
    std::size_t index = 0;
    int64_t timestamp_ns = 0;
    std::vector<uint8_t> data;
  };
  void run();

  std::string uri_;
  std::size_t max_queue_;
  Writer writer_;  // used by the writer thread only (and by stop() after joining it)
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Item> queue_;
  std::vector<std::string> topic_names_;
  std::size_t queued_messages_ = 0;
  bool stopping_ = false, stopped_ = false;
  std::string error_;
  RecorderStats stats_;
  BagMetadata final_metadata_;
  std::thread thread_;
};

}  // namespace vlrr::bag
