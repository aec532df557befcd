#include "participants/foxglove_bridge/node.hpp"

#include <spdlog/spdlog.h>

#include <chrono>

namespace vlrr::foxglove {

std::function<void(BridgeConfig&)> BridgeConfig::add_flags(CLI::App& app) {
  auto address = std::make_shared<std::string>();
  auto port = std::make_shared<int>(-1);
  app.add_option("--address", *address, "address to serve on (default 127.0.0.1; 0.0.0.0: every interface, for a lab)");
  app.add_option("--port", *port, "port to serve on (default 8765; 0: any free port, printed at start)")
      ->check(CLI::Range(0, 65535));
  return [address, port](BridgeConfig& c) {
    if (!address->empty()) c.server.address = *address;
    if (*port >= 0) c.server.port = static_cast<uint16_t>(*port);
  };
}

std::size_t BridgeSink::add_topic(const bag::TopicInfo& topic) {
  std::lock_guard<std::mutex> l(mutex_);
  for (std::size_t i = 0; i < names_.size(); ++i)
    if (names_[i] == topic.name) return i;
  uint32_t channel = 0;
  if (topic.message_definition.empty()) {
    spdlog::warn("not advertising {} [{}]: no message definition for its type", topic.name, topic.type);
  } else {
    Channel c;
    c.topic = topic.name;
    c.encoding = topic.serialization_format.empty() ? "cdr" : topic.serialization_format;
    c.schema_name = topic.type;
    c.schema = topic.message_definition;
    channel = server_.add_channel(std::move(c));
    spdlog::info("advertising {} [{}] as channel {}", topic.name, topic.type, channel);
  }
  names_.push_back(topic.name);
  channels_.push_back(channel);
  return names_.size() - 1;
}

bool BridgeSink::push(std::size_t topic, int64_t timestamp_ns, std::vector<uint8_t> data) {
  uint32_t channel = 0;
  {
    std::lock_guard<std::mutex> l(mutex_);
    if (topic < channels_.size()) channel = channels_[topic];
  }
  if (channel == 0) return false;
  server_.publish(channel, static_cast<uint64_t>(std::max<int64_t>(0, timestamp_ns)), data.data(), data.size());
  return true;
}

BridgeNode::BridgeNode(const NodeContext& ctx, const BridgeConfig& cfg)
    : ctx_(ctx), cfg_(cfg), server_(cfg.server), sink_(server_) {
  tap_ = std::make_unique<dds::BagRecorderNode>(ctx_.participant, *ctx_.discovery, sink_, true, std::set<std::string>{},
                                                "vlrr-foxglove-bridge");
  spdlog::info("serving foxglove.websocket.v1 on ws://{}:{}", cfg_.server.address, server_.port());
  thread_ = std::thread([this] { loop(); });
}

BridgeNode::~BridgeNode() {
  stop_ = true;
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  tap_.reset();  // no DDS callback reaches the server after this
  log_stats();   // the final account, clients still connected
}

void BridgeNode::log_stats() {
  const ServerStats s = server_.stats();
  for (const auto& c : s.clients)
    spdlog::info("client {}: {} subscriptions, {} sent, {} dropped, {} queued", c.remote, c.subscriptions, c.sent,
                 c.dropped, c.queued);
  if (s.rejected > 0 || s.refused > 0)
    spdlog::info("{} client messages rejected, {} handshakes refused", s.rejected, s.refused);
}

void BridgeNode::loop() {
  auto next_stats = std::chrono::steady_clock::now() + std::chrono::duration<double>(cfg_.stats_period_s);
  std::unique_lock<std::mutex> l(mutex_);
  while (!stop_) {
    tap_->poll();  // new writers: new topics, advertised as they appear
    if (std::chrono::steady_clock::now() >= next_stats) {
      next_stats += std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(cfg_.stats_period_s));
      log_stats();
    }
    wake_.wait_for(l, std::chrono::milliseconds(200), [this] { return stop_.load(); });
  }
}

}  // namespace vlrr::foxglove
