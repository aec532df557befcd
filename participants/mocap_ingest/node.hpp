// vlrr-mocap-ingest's node: motion-capture UDP in (Vicon Tracker or NatNet), the tracked
// body's PoseStamped (/vlrr/mocap/<body>/pose) and Odometry with twist (/vlrr/odom) out,
// stamped receive time minus the configured latency. Parsing, health and estimation are
// in participants/lib/mocap/ingest.hpp; this owns the socket and the DDS writers.
#pragma once

#include <atomic>
#include <thread>

#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "participants/lib/dds/node.hpp"
#include "participants/lib/base/udp.hpp"
#include "participants/lib/mocap/ingest.hpp"

namespace vlrr::mocap {

struct IngestNodeConfig {
  MocapConfig mocap;
  std::string bind_address = "0.0.0.0";  // local address to receive on
  int port = 51001;                      // Vicon Tracker's default; NatNet data: 1511
  std::string multicast_group;           // e.g. NatNet's 239.255.42.99; empty: unicast
  double status_period_s = 5.0;          // [s] counters to the log this often
  template <class V>
  void visit(V& v) {
    v("mocap", mocap);
    v("bind_address", bind_address);
    v("port", port, in_range(1, 65535));
    v("multicast_group", multicast_group);
    v("status_period_s", status_period_s, greater_than(0.0));
  }
};

class IngestNode {
 public:
  IngestNode(const NodeContext& ctx, const IngestNodeConfig& config);
  ~IngestNode();

 private:
  void loop();
  void log_counters(const char* why);

  NodeContext ctx_;
  IngestNodeConfig cfg_;
  MocapIngest ingest_;
  net::UdpReceiver socket_;
  dds::Writer<nav_msgs::msg::dds_::Odometry_>* odom_ = nullptr;
  dds::Writer<geometry_msgs::msg::dds_::PoseStamped_>* pose_ = nullptr;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace vlrr::mocap
