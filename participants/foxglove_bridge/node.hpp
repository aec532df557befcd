// vlrr-foxglove-bridge's node: the live view of a mission for Foxglove and Lichtblick, without
// ROS 2, as foxglove_bridge serves a ROS 2 robot.
//
// In : every topic on the bus (registry topics, each vehicle's namespaced topics, anything
//      else), raw CDR, through the same tap as `vlrr bag record --all` (dds::BagRecorderNode:
//      readers that match what each writer offers; the latched topics from the start).
// Out: a WebSocket server (participants/lib/foxglove), subprotocol foxglove.websocket.v1,
//      on ws://127.0.0.1:8765 by default (--address 0.0.0.0 for a lab network, --port):
//      one channel per topic whose type idl/ declares (encoding cdr, schema its full ros2msg
//      definition, schemaEncoding ros2msg), advertised as it appears; Message Data frames with
//      the DDS receive time. Topics of a type without a definition are not advertised (no
//      client could decode them) and named once in the log.
// The bridge only reads the bus: it offers no client publishing, services or parameters, so
// a Foxglove user cannot command the vehicle through it. A slow or vanished client costs only
// its bounded queue (server.hpp); the DDS threads never wait for a client.
#pragma once

#include <CLI/CLI.hpp>

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "participants/lib/bag/recorder.hpp"
#include "participants/lib/dds/bag_node.hpp"
#include "participants/lib/dds/node.hpp"
#include "participants/lib/foxglove/server.hpp"

namespace vlrr::foxglove {

struct BridgeConfig {
  ServerOptions server;
  double stats_period_s = 10.0;  // [s] the clients' sent/dropped counts in the log
  template <class V>
  void visit(V& v) {
    v("address", server.address);
    v("port", server.port);
    v("max_queue_messages", server.max_queue_messages, at_least(1));
    v("max_queue_bytes", server.max_queue_bytes, at_least(1024));
    v("max_socket_buffer_bytes", server.max_socket_buffer_bytes, at_least(1024));
    v("max_incoming_bytes", server.max_incoming_bytes, at_least(1024));
    v("stats_period_s", stats_period_s, in_range(0.1, 3600.0));
  }
  // --address and --port, over the config file's values.
  static std::function<void(BridgeConfig&)> add_flags(CLI::App& app);
};

// What the tap hands over, to the server: a channel per topic (when its definition is known),
// each message to the clients subscribed to it.
class BridgeSink : public bag::MessageSink {
 public:
  explicit BridgeSink(Server& server) : server_(server) {}
  std::size_t add_topic(const bag::TopicInfo& topic) override;
  bool push(std::size_t topic, int64_t timestamp_ns, std::vector<uint8_t> data) override;

 private:
  Server& server_;
  std::mutex mutex_;
  std::vector<std::string> names_;
  std::vector<uint32_t> channels_;  // per topic index; 0: not advertised
};

class BridgeNode {
 public:
  static constexpr bool kWantsDiscovery = true;
  BridgeNode(const NodeContext& ctx, const BridgeConfig& cfg);
  ~BridgeNode();

 private:
  void loop();
  void log_stats();

  NodeContext ctx_;
  BridgeConfig cfg_;
  Server server_;
  BridgeSink sink_;
  std::unique_ptr<dds::BagRecorderNode> tap_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
  std::thread thread_;
};

}  // namespace vlrr::foxglove
