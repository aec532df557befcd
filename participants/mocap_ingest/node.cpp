#include "participants/mocap_ingest/node.hpp"

#include "participants/lib/dds/convert.hpp"
#include "participants/lib/base/topics.hpp"

namespace vlrr::mocap {

IngestNode::IngestNode(const NodeContext& ctx, const IngestNodeConfig& config)
    : ctx_(ctx),
      cfg_(config),
      ingest_(config.mocap),
      socket_(config.bind_address, static_cast<uint16_t>(config.port), config.multicast_group) {
  const std::string body = cfg_.mocap.is_vicon() ? cfg_.mocap.body_name : "body" + std::to_string(cfg_.mocap.body_id);
  odom_ = &ctx_.participant.writer<nav_msgs::msg::dds_::Odometry_PubSubType>(topics::odom());
  pose_ = &ctx_.participant.writer<geometry_msgs::msg::dds_::PoseStamped_PubSubType>(topics::mocap_pose(body));
  spdlog::info("{} stream on {}:{}{}, tracking '{}' -> {} and {}", cfg_.mocap.source, cfg_.bind_address, cfg_.port,
               cfg_.multicast_group.empty() ? "" : " (multicast " + cfg_.multicast_group + ")", body,
               topics::odom().ros_name, topics::mocap_pose(body).ros_name);
  thread_ = std::thread([this] { loop(); });
}

IngestNode::~IngestNode() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  log_counters("final");
}

void IngestNode::log_counters(const char* why) {
  const HealthCounters& c = ingest_.counters();
  spdlog::info("{} counters: {} datagrams, {} published, {} dropped frames, {} duplicates, {} out of order, "
               "{} occluded, {} missing, {} malformed, {} stale events",
               why, c.datagrams, c.published, c.frames_dropped, c.duplicates, c.out_of_order, c.body_occluded,
               c.body_missing, c.malformed, c.stale_events);
}

void IngestNode::loop() {
  std::vector<uint8_t> buf;
  RateLimiter bad(1.0), stale(1.0);
  double next_status = ctx_.clock.now_s() + cfg_.status_period_s;
  bool was_stale = false;
  while (!stop_) {
    // 65536 bytes hold any UDP datagram, so nothing is ever cut short here.
    if (socket_.receive(buf, 0.05, 65536)) {
      const double now = ctx_.clock.now_s();
      if (ingest_.on_datagram(buf.data(), buf.size(), now)) {
        const MocapSample& s = ingest_.output();
        models::State x;
        x.segment<3>(models::kP) = s.state.p_W;
        x.segment<3>(models::kV) = s.state.twist_valid ? s.state.v_W : Eigen::Vector3d::Zero();
        x[models::kQ] = s.state.q_WB.w();
        x[models::kQ + 1] = s.state.q_WB.x();
        x[models::kQ + 2] = s.state.q_WB.y();
        x[models::kQ + 3] = s.state.q_WB.z();
        x.segment<3>(models::kW) = s.state.twist_valid ? s.state.w_B : Eigen::Vector3d::Zero();
        const auto stamp = static_cast<int64_t>(s.stamp_s * 1e9);
        odom_->write(convert::to_odometry(x, stamp));
        pose_->write(convert::to_pose_stamped(x, stamp));
      } else if (ingest_.last_error()) {
        uint64_t held = 0;
        if (bad.allow(ctx_.clock.now_ns(), &held))
          spdlog::warn("rejected datagram ({} bytes): {} (+{} more since the last report)", buf.size(),
                       ingest_.last_error()->message, held);
      }
    }
    const double now = ctx_.clock.now_s();
    const bool is_stale = ingest_.update(now);
    if (is_stale && !was_stale && stale.allow(ctx_.clock.now_ns()))
      spdlog::warn("mocap stream stale: no frame of the body for {} s; publishing nothing until it returns",
                   cfg_.mocap.health.stale_timeout_s);
    if (!is_stale && was_stale) spdlog::info("mocap stream back");
    was_stale = is_stale;
    if (now >= next_status) {
      log_counters("status");
      next_status = now + cfg_.status_period_s;
    }
  }
}

}  // namespace vlrr::mocap
