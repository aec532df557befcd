#include "participants/lib/bag/recorder.hpp"

#include <algorithm>
#include <chrono>

namespace vlrr::bag {

namespace {
constexpr auto kWakePeriod = std::chrono::milliseconds(20);
constexpr std::size_t kWakeBacklog = 500;
}  // namespace

Recorder::Recorder(WriterOptions options, std::size_t max_queue)
    : uri_(options.uri), max_queue_(std::max<std::size_t>(max_queue, 1)), writer_(std::move(options)) {
  uri_ = writer_.uri();
  thread_ = std::thread([this] { run(); });
}

Recorder::~Recorder() {
  try {
    stop();
  } catch (const std::exception&) {
    // reported by stop() to callers that call it
  }
}

std::size_t Recorder::add_topic(const TopicInfo& topic) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (std::size_t i = 0; i < topic_names_.size(); ++i)
    if (topic_names_[i] == topic.name) return i;
  topic_names_.push_back(topic.name);
  Item it;
  it.is_topic = true;
  it.topic = topic;
  it.index = topic_names_.size() - 1;
  queue_.push_back(std::move(it));
  cv_.notify_one();
  return topic_names_.size() - 1;
}

bool Recorder::push(std::size_t topic, int64_t timestamp_ns, std::vector<uint8_t> data) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.received;
    if (stopping_ || !error_.empty() || queued_messages_ >= max_queue_ || topic >= topic_names_.size()) {
      ++stats_.dropped;
      return false;
    }
    Item it;
    it.index = topic;
    it.timestamp_ns = timestamp_ns;
    it.data = std::move(data);
    queue_.push_back(std::move(it));
    ++queued_messages_;
    stats_.queue_high_water = std::max(stats_.queue_high_water, queued_messages_);
    // The writer thread wakes by itself every kWakePeriod and takes everything queued: a
    // wake-up per message would cost a context switch each. Only a large backlog calls it.
    if (queued_messages_ < kWakeBacklog) return true;
  }
  cv_.notify_one();
  return true;
}

void Recorder::run() {
  std::deque<Item> batch;
  for (;;) {
    bool stopping = false;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      // Wakes every kWakePeriod (and on a backlog or stop): messages are taken in batches,
      // and an open transaction is committed in time.
      cv_.wait_for(lock, kWakePeriod, [this] { return queued_messages_ >= kWakeBacklog || stopping_; });
      batch.swap(queue_);
      stopping = stopping_;
    }
    std::size_t done = 0;
    try {
      for (auto& it : batch) {
        if (it.is_topic) {
          writer_.add_topic(it.topic);
        } else {
          writer_.write(it.index, it.timestamp_ns, it.data);
          ++done;
        }
      }
      writer_.flush_if_due();
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = e.what();
      std::size_t lost = 0;
      for (const auto& it : batch) lost += it.is_topic ? 0 : 1;
      stats_.dropped += lost - done;
      stats_.written += done;
      for (const auto& q : queue_) stats_.dropped += q.is_topic ? 0 : 1;
      queued_messages_ = 0;
      queue_.clear();
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stats_.written += done;
      queued_messages_ -= done;
    }
    batch.clear();
    if (stopping) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (queue_.empty()) return;
    }
  }
}

void Recorder::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopped_) {
      if (!error_.empty()) throw std::runtime_error(error_);
      return;
    }
    stopping_ = true;
  }
  cv_.notify_one();
  if (thread_.joinable()) thread_.join();
  std::string close_error;
  try {
    writer_.close();
  } catch (const std::exception& e) {
    close_error = e.what();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  stopped_ = true;
  final_metadata_ = writer_.metadata();
  if (error_.empty()) error_ = close_error;
  if (!error_.empty()) throw std::runtime_error(error_);
}

std::string Recorder::error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

RecorderStats Recorder::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

BagMetadata Recorder::metadata() const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (stopped_) return final_metadata_;
  return {};
}

}  // namespace vlrr::bag
