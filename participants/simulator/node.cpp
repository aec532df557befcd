#include "participants/simulator/node.hpp"

#include <chrono>

#include "participants/lib/dds/convert.hpp"
#include "participants/lib/scene/scene.hpp"
#include "participants/lib/base/topics.hpp"

namespace vlrr::sim {

namespace {
struct World {
  Eigen::Vector3d start;
  std::vector<world::Obstacle> obstacles;
};
World world_of(const SimConfig& cfg) {
  World w{Eigen::Vector3d(cfg.start[0], cfg.start[1], cfg.start[2]), {}};
  if (cfg.scene.empty()) return w;
  const Scene s = load_scene(cfg.scene);
  w.start = Eigen::Vector3d(s.start[0], s.start[1], s.start[2]);
  w.obstacles = s.world_obstacles();
  return w;
}
}  // namespace

SimulatorNode::SimulatorNode(const NodeContext& ctx, const SimConfig& config)
    : ctx_(ctx), cfg_(config), mocap_out_(config.mocap.address, static_cast<uint16_t>(config.mocap.port)) {
  const World w = world_of(cfg_);
  core_ = std::make_unique<SimCore>(cfg_, w.start, w.obstacles);
  truth_ = &ctx_.participant.writer<nav_msgs::msg::dds_::Odometry_PubSubType>(topics::sim_truth());
  ctx_.participant.reader<vlrr_msgs::msg::dds_::MotorCommand_PubSubType>(
      topics::control_approved(), [this](const vlrr_msgs::msg::dds_::MotorCommand_& m, const dds::SampleMeta&) {
        // Stamped on arrival: a physics loop descheduled for a while (a loaded machine)
        // then applies it from when it came, and does not cut the motors for its own stall.
        const double t = since_start_s();
        std::lock_guard<std::mutex> l(cmd_mutex_);
        pending_cmd_ = convert::from_motor_command(m);
        pending_cmd_t_ = t;
      });
  spdlog::info("simulating from ({:.2f}, {:.2f}, {:.2f}) with {} obstacles; Vicon stream to {}:{} at {} Hz as '{}'",
               w.start.x(), w.start.y(), w.start.z(), w.obstacles.size(), cfg_.mocap.address, cfg_.mocap.port,
               cfg_.mocap.rate_hz, cfg_.mocap.body_name);
  thread_ = std::thread([this] { loop(); });
}

SimulatorNode::~SimulatorNode() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  spdlog::info("simulated {:.2f} s, {} commands, {} mocap frames, {} collisions, min clearance {:.3f} m",
               core_->time_s(), core_->commands(), core_->frames_sent(), core_->plant().collisions(),
               core_->plant().min_clearance_m());
}

void SimulatorNode::loop() {
  using clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration<double>(1.0 / cfg_.physics_rate_hz);
  const double truth_period = cfg_.truth_rate_hz > 0 ? 1.0 / cfg_.truth_rate_hz : 1e18;
  double next_truth = 0.0;
  int collisions = 0;
  bool was_cut = false;
  RateLimiter warn(1.0);
  auto next = t0_;
  while (!stop_) {
    const double t = since_start_s();
    {
      std::lock_guard<std::mutex> l(cmd_mutex_);
      if (pending_cmd_) {
        core_->command(*pending_cmd_, std::min(pending_cmd_t_, t));
        pending_cmd_.reset();
      }
    }
    core_->advance_to(t);
    for (const auto& d : core_->mocap_due(t))
      if (!mocap_out_.send(d) && warn.allow(ctx_.clock.now_ns())) spdlog::warn("mocap datagram not sent");
    if (t >= next_truth) {
      truth_->write(convert::to_odometry(core_->plant().state(), ctx_.clock.now_ns()));
      next_truth = t + truth_period;
    }
    if (core_->plant().collisions() > collisions) {
      collisions = core_->plant().collisions();
      const auto& e = core_->plant().collision_events().back();
      spdlog::warn("COLLISION with obstacle {} at ({:.2f}, {:.2f}, {:.2f})", e.obstacle, e.p_W.x(), e.p_W.y(),
                   e.p_W.z());
    }
    if (core_->motors_cut() != was_cut) {
      was_cut = core_->motors_cut();
      if (was_cut) spdlog::warn("no approved command for {} s: motors cut", cfg_.command_timeout_s);
      else spdlog::info("commands again: motors on");
    }
    next += std::chrono::duration_cast<clock::duration>(period);
    const auto now = clock::now();
    if (next < now - std::chrono::milliseconds(100)) next = now;  // fell far behind: do not race to catch up
    std::this_thread::sleep_until(next);
  }
}

}  // namespace vlrr::sim
