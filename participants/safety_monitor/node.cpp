#include "participants/safety_monitor/node.hpp"

#include <chrono>
#include <cmath>

#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "nav_msgs/msg/PathPubSubTypes.h"
#include "participants/lib/dds/convert.hpp"
#include "participants/lib/base/topics.hpp"
#include "vlrr_msgs/msg/MissionPlanPubSubTypes.h"
#include "vlrr_msgs/msg/OperatorCommandPubSubTypes.h"
#include "vlrr_msgs/msg/TrajectoryPubSubTypes.h"

namespace vlrr::safety {

namespace {
double seconds(int64_t ns) { return static_cast<double>(ns) * 1e-9; }
}  // namespace

SafetyMonitorNode::SafetyMonitorNode(const NodeContext& ctx, const SafetyNodeConfig& cfg)
    : ctx_(ctx), cfg_(cfg), monitor_(cfg.safety, cfg.vehicle) {
  approved_ = &ctx_.participant.writer<vlrr_msgs::msg::dds_::MotorCommand_PubSubType>(topics::control_approved());
  status_ = &ctx_.participant.writer<vlrr_msgs::msg::dds_::SafetyStatus_PubSubType>(topics::safety_status());

  ctx_.participant.reader<nav_msgs::msg::dds_::Odometry_PubSubType>(
      topics::odom(), [this](const nav_msgs::msg::dds_::Odometry_& m, const dds::SampleMeta&) {
        Odometry o;
        o.stamp_s = seconds(convert::from_time(m.header().stamp()));
        o.x = convert::from_odometry(m);
        std::lock_guard<std::mutex> l(mutex_);
        monitor_.on_odometry(o);
      });

  dds::ReaderEvents events;
  events.deadline_missed = [this](const eprosima::fastdds::dds::RequestedDeadlineMissedStatus& s) {
    std::lock_guard<std::mutex> l(mutex_);
    monitor_.controller_dead(ctx_.clock.now_s());
    static RateLimiter warn(1.0);
    if (warn.allow(ctx_.clock.now_ns())) spdlog::warn("proposal deadline missed ({} in all): controller dead", s.total_count);
  };
  events.liveliness_changed = [this](const eprosima::fastdds::dds::LivelinessChangedStatus& s) {
    if (s.not_alive_count_change > 0 || (s.alive_count == 0 && s.alive_count_change < 0)) {
      std::lock_guard<std::mutex> l(mutex_);
      monitor_.controller_dead(ctx_.clock.now_s());
      spdlog::warn("controller liveliness lost: fallback in charge");
    }
  };
  ctx_.participant.reader<vlrr_msgs::msg::dds_::MotorCommand_PubSubType>(
      topics::control_proposed(),
      [this](const vlrr_msgs::msg::dds_::MotorCommand_& m, const dds::SampleMeta&) {
        MotorCommand c;
        c.stamp_s = seconds(convert::from_time(m.stamp()));
        c.seq = m.seq();
        c.u_N = convert::from_motor_command(m);
        {
          std::lock_guard<std::mutex> l(mutex_);
          monitor_.on_proposal(c);
          proposal_source_ = m.source();
          new_proposal_ = true;
        }
        wake_.notify_one();
      },
      events);

  ctx_.participant.reader<nav_msgs::msg::dds_::Path_PubSubType>(
      topics::nmpc_path(), [this](const nav_msgs::msg::dds_::Path_& m, const dds::SampleMeta&) {
        std::vector<control::PathPoint> path;
        path.reserve(m.poses().size());
        for (const auto& ps : m.poses()) {
          control::PathPoint pt;
          pt.t_s = seconds(convert::from_time(ps.header().stamp()));
          pt.p_W = Eigen::Vector3d(ps.pose().position().x(), ps.pose().position().y(), ps.pose().position().z());
          const auto& q = ps.pose().orientation();
          pt.q_WB = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
          if (pt.p_W.allFinite()) path.push_back(pt);
        }
        std::lock_guard<std::mutex> l(mutex_);
        monitor_.on_predicted_path(std::move(path));
      });

  // The controller's plan: followed by the fallback and the rollout (safety.follow_plan).
  // One that cannot be followed (not ok, malformed) clears the plan: the straight brake.
  ctx_.participant.reader<vlrr_msgs::msg::dds_::Trajectory_PubSubType>(
      topics::nmpc_trajectory(), [this](const vlrr_msgs::msg::dds_::Trajectory_& m, const dds::SampleMeta&) {
        const control::PlannedTrajectory t = convert::from_trajectory(m);
        auto plan = t.ok ? track_plan_of(t, cfg_.vehicle) : nullptr;
        if (plan && plan->empty()) plan = nullptr;
        if (!t.ok && m.status() == vlrr_msgs::msg::Trajectory_Constants::STATUS_OK)
          spdlog::warn("trajectory {} of plan '{}' refused: {}; the fallback brakes straight", m.id(), m.plan_id(),
                       t.status);
        else if (plan)
          spdlog::info("trajectory {} of plan '{}': {} points, {:.2f} s{}", m.id(), m.plan_id(), m.points().size(),
                       plan->end_s(), cfg_.safety.follow_plan ? "" : " (not followed: safety.follow_plan is off)");
        std::lock_guard<std::mutex> l(mutex_);
        monitor_.set_plan(std::move(plan));
      });

  ctx_.participant.reader<vlrr_msgs::msg::dds_::MissionPlan_PubSubType>(
      topics::mission_plan(), [this](const vlrr_msgs::msg::dds_::MissionPlan_& m, const dds::SampleMeta&) {
        if (m.status() != vlrr_msgs::msg::MissionPlan_Constants::STATUS_OK) return;
        const auto& f = cfg_.safety;
        const control::Mission mission = convert::to_mission(m, f.arena.box());
        spdlog::info("plan '{}': {} obstacles guarded", m.request_id(), mission.obstacles.size());
        std::lock_guard<std::mutex> l(mutex_);
        monitor_.set_mission(mission);
      });
  // The operator's commands: obeyed from the next tick, which runs at once.
  ctx_.participant.reader<vlrr_msgs::msg::dds_::OperatorCommand_PubSubType>(
      topics::operator_command(), [this](const vlrr_msgs::msg::dds_::OperatorCommand_& m, const dds::SampleMeta&) {
        OperatorVerdict v;
        {
          std::lock_guard<std::mutex> l(mutex_);
          v = monitor_.operator_command(m.command(), ctx_.clock.now_s());
          new_proposal_ = true;  // tick now: the command's first output without waiting a period
        }
        wake_.notify_one();
        if (v.accepted)
          spdlog::warn("operator '{}' #{}: {}", m.source(), m.seq(), v.text);
        else
          spdlog::error("operator '{}' #{}: {}", m.source(), m.seq(), v.text);
      });
  ctx_.participant.reader<vlrr_msgs::msg::dds_::OperatorCommand_PubSubType>(
      topics::operator_heartbeat(), [this](const vlrr_msgs::msg::dds_::OperatorCommand_&, const dds::SampleMeta&) {
        std::lock_guard<std::mutex> l(mutex_);
        monitor_.on_operator_heartbeat(ctx_.clock.now_s());  // its arrival: the link, not the sender's clock
      });
  if (cfg_.safety.deadman_timeout_s > 0)
    spdlog::info("dead-man on: the operator's heartbeat missing {} s holds, {} s more lands",
                 cfg_.safety.deadman_timeout_s, cfg_.safety.deadman_land_after_s);
  spdlog::info("safety monitor: approved commands at >= {} Hz", cfg_.node.output_rate_hz);
  if (!cfg_.node.trace_csv.empty()) {
    trace_.open(cfg_.node.trace_csv);
    if (!trace_) throw ConfigError("node.trace_csv: cannot write '" + cfg_.node.trace_csv + "'");
    trace_ << "t_s,state,reasons,source,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,plan_t_s,plan_error_m,plan_error_mps,"
              "odom_age_ms,proposal_age_ms,u0_N,u1_N,u2_N,u3_N\n";
  }
  thread_ = std::thread([this] { loop(); });
}

SafetyMonitorNode::~SafetyMonitorNode() {
  stop_ = true;
  wake_.notify_one();
  if (thread_.joinable()) thread_.join();
}

void SafetyMonitorNode::publish_status(const MonitorStatus& st, int64_t now_ns) {
  vlrr_msgs::msg::dds_::SafetyStatus_ m;
  m.stamp(convert::to_time(now_ns));
  m.state(static_cast<uint8_t>(st.state));
  m.reasons(st.reasons);
  m.reason_text(st.reason_text);
  m.min_clearance_m(std::isfinite(st.min_clearance_m) ? st.min_clearance_m : 1e9);
  m.clearance_m(std::isfinite(st.clearance_m) ? st.clearance_m : 1e9);
  m.proposals(st.counters.proposals);
  m.approved(st.counters.approved);
  m.vetoed(st.counters.vetoed);
  m.fallback_commands(st.counters.fallback_commands);
  m.odom_age_ms(std::isfinite(st.odom_age_ms) ? st.odom_age_ms : -1.0);
  m.proposal_age_ms(std::isfinite(st.proposal_age_ms) ? st.proposal_age_ms : -1.0);
  status_->write(m);
}

void SafetyMonitorNode::loop() {
  using clock = std::chrono::steady_clock;
  const auto period =
      std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(1.0 / cfg_.node.output_rate_hz));
  const double status_period = 1.0 / cfg_.node.status_rate_hz;
  double next_status = 0.0;
  uint64_t seq = 0;
  MonitorState last_state = MonitorState::kWaiting;
  OperatorOverride last_op = OperatorOverride::kNone;
  uint32_t last_reasons = 0;
  auto last_out = clock::now();
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    // Wake on a proposal, or when the output period runs out without one.
    wake_.wait_until(lock, last_out + period, [this] { return new_proposal_ || stop_.load(); });
    if (stop_) break;
    new_proposal_ = false;
    const int64_t now_ns = ctx_.clock.now_ns();
    const TickOutput out = monitor_.tick(seconds(now_ns));
    const MonitorStatus st = monitor_.status();
    const OperatorOverride op = monitor_.operator_override();
    // Approved: the controller's own name (traceable in bags); fallback: "fallback:<mode>".
    const std::string source = out.from_proposal ? proposal_source_ : out.source;
    const models::State x = monitor_.estimate();  // for the trace, read under the lock
    last_out = clock::now();
    lock.unlock();
    approved_->write(convert::to_motor_command(out.u_N, now_ns, seq++, source));
    if (trace_.is_open())  // after the command is out: the file never delays it
      trace_ << fmt::format("{:.4f},{},{},{},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.1f},{:.1f},"
                            "{:.3f},{:.3f},{:.3f},{:.3f}\n",
                            seconds(now_ns), state_name(st.state), st.reason_text, source, x[0], x[1], x[2], x[models::kV],
                            x[models::kV + 1], x[models::kV + 2], st.plan_t_s, st.plan_error_m, st.plan_error_mps, st.odom_age_ms,
                            st.proposal_age_ms, out.u_N[0], out.u_N[1], out.u_N[2], out.u_N[3]);
    const double t = seconds(now_ns);
    if (st.state != last_state) {
      std::string plan;
      if (std::isfinite(st.plan_t_s))
        plan = fmt::format("; plan t {:.2f} s, {:.2f} m and {:.2f} m/s off it", st.plan_t_s, st.plan_error_m,
                           st.plan_error_mps);
      spdlog::info("state {} -> {} ({}{}; {})", state_name(last_state), state_name(st.state),
                   st.reason_text.empty() ? "no reason" : st.reason_text, plan, out.source);
    }
    if (t >= next_status || st.state != last_state || (st.reasons != 0 && last_reasons == 0)) {
      publish_status(st, now_ns);
      next_status = t + status_period;
    }
    if (op != last_op) {
      static const char* const names[] = {"none", "hold", "land", "kill"};
      spdlog::warn("operator override: {} -> {}", names[static_cast<int>(last_op)], names[static_cast<int>(op)]);
      last_op = op;
    }
    last_state = st.state;
    last_reasons = st.reasons;
    lock.lock();
  }
}

}  // namespace vlrr::safety
