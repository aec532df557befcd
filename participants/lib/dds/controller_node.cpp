#include "participants/lib/dds/controller_node.hpp"

#include <algorithm>
#include <chrono>

#include "models/quadrotor.hpp"
#include "participants/lib/control/latency_compensation.hpp"
#include "participants/lib/dds/convert.hpp"
#include "participants/lib/base/topics.hpp"

namespace vlrr::control {

ControllerNode::ControllerNode(const NodeContext& ctx, const ControllerNodeParams& params,
                               const models::VehicleParams& vehicle, std::unique_ptr<Controller> controller,
                               std::string preset)
    : ctx_(ctx), params_(params), vehicle_(vehicle), controller_(std::move(controller)), preset_(std::move(preset)) {
  proposed_ = &ctx_.participant.writer<vlrr_msgs::msg::dds_::MotorCommand_PubSubType>(topics::control_proposed());
  path_ = &ctx_.participant.writer<nav_msgs::msg::dds_::Path_PubSubType>(topics::nmpc_path());
  status_ = &ctx_.participant.writer<vlrr_msgs::msg::dds_::NmpcStatus_PubSubType>(topics::nmpc_status());
  trajectory_ = &ctx_.participant.writer<vlrr_msgs::msg::dds_::Trajectory_PubSubType>(topics::nmpc_trajectory());
  ctx_.participant.reader<nav_msgs::msg::dds_::Odometry_PubSubType>(
      topics::odom(), [this](const nav_msgs::msg::dds_::Odometry_& m, const dds::SampleMeta&) {
        const models::State x = convert::from_odometry(m);
        std::lock_guard<std::mutex> l(mutex_);
        odom_ = x;
        odom_stamp_ns_ = convert::from_time(m.header().stamp());
      });
  ctx_.participant.reader<vlrr_msgs::msg::dds_::MissionPlan_PubSubType>(
      topics::mission_plan(),
      [this](const vlrr_msgs::msg::dds_::MissionPlan_& m, const dds::SampleMeta&) { on_plan(m); });
  spdlog::info("controller '{}' ({}) at {} Hz", controller_->name(), preset_, params_.rate_hz);
  thread_ = std::thread([this] { loop(); });
}

ControllerNode::~ControllerNode() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void ControllerNode::on_plan(const vlrr_msgs::msg::dds_::MissionPlan_& plan) {
  if (plan.status() != vlrr_msgs::msg::MissionPlan_Constants::STATUS_OK) {
    spdlog::warn("plan '{}' failed in perception: {}; holding", plan.request_id(), plan.error());
    return;
  }
  Mission m = convert::to_mission(plan, params_.arena.box());
  spdlog::info("plan '{}': {} targets, {} obstacles", m.request_id, m.targets_W.size(), m.obstacles.size());
  std::lock_guard<std::mutex> l(mutex_);
  pending_mission_ = std::move(m);
}

void ControllerNode::loop() {
  using clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(1.0 / params_.rate_hz));
  const double path_period = params_.path_rate_hz > 0 ? 1.0 / params_.path_rate_hz : 1e18;
  const auto t0 = clock::now();
  auto next = t0;
  uint64_t seq = 0, replaced = 0;
  bool have_mission = false;
  double next_path = 0.0;
  RateLimiter warn(1.0);
  models::Input u_last = models::hover_input(vehicle_);
  std::shared_ptr<const PlannedTrajectory> shared_plan;  // the last one written
  while (!stop_) {
    next += period;
    std::optional<models::State> x;
    int64_t stamp = 0;
    std::optional<Mission> mission;
    {
      std::lock_guard<std::mutex> l(mutex_);
      x = odom_;
      stamp = odom_stamp_ns_;
      if (x) {  // a plan that came before the first odometry waits for it (it used to be dropped)
        mission.swap(pending_mission_);
        if (mission) plan_id_ = mission->request_id;
      }
    }
    const double t = std::chrono::duration<double>(clock::now() - t0).count();
    const int64_t now_ns = ctx_.clock.now_ns();
    if (!x) {  // nothing to control yet
      std::this_thread::sleep_until(next);
      continue;
    }
    if (mission) {
      controller_->set_mission(*mission, *x);
      have_mission = true;
    } else if (!have_mission) {  // hold where the vehicle is until a plan arrives
      Mission hold;
      hold.request_id = "";
      hold.targets_W.push_back(x->segment<3>(models::kP));
      hold.arena = params_.arena.box();
      controller_->set_mission(hold, *x);
      have_mission = true;
      spdlog::info("no plan yet: holding at ({:.2f}, {:.2f}, {:.2f})", (*x)[0], (*x)[1], (*x)[2]);
    }
    // Latency compensation (see ControllerNodeParams).
    const models::State xp =
        predict_for_command(vehicle_, *x, u_last, static_cast<double>(now_ns - stamp) * 1e-9, params_.predict_ahead_s,
                            params_.compensate_odom_age, params_.max_prediction_s);
    models::Input u = controller_->update(t + params_.predict_ahead_s, xp);
    if (!u.allFinite()) {
      u = models::hover_input(vehicle_);
      ++replaced;
      if (warn.allow(now_ns)) spdlog::error("controller returned a non-finite command ({} so far): hover force sent", replaced);
    }
    // A new plan goes out before the first proposal that flies it.
    if (auto plan = controller_->planned_trajectory(); plan && plan != shared_plan) {
      shared_plan = plan;
      if (plan->ok)
        spdlog::info("trajectory {} ({}): {:.2f} s to the last target, flown {:.0f} ms after it was asked for",
                     plan->id, plan->why, plan->planned_s, plan->latency_s * 1e3);
      else if (plan->status.rfind("no_targets", 0) == 0)  // the hold before the first plan, a finished mission
        spdlog::info("trajectory {} ({}): no target; holding", plan->id, plan->why);
      else
        spdlog::warn("trajectory {} ({}): {}; holding", plan->id, plan->why, plan->status);
      trajectory_->write(convert::to_trajectory(*plan, now_ns, plan_id_));
    }
    proposed_->write(convert::to_motor_command(u, now_ns, seq++, controller_->name()));
    u_last = u;

    const ControllerStatus cs = controller_->status();
    const TargetSequencer& sq = controller_->sequencer();
    vlrr_msgs::msg::dds_::NmpcStatus_ st;
    st.stamp(convert::to_time(now_ns));
    st.controller(controller_->name());
    st.preset(preset_);
    st.solve_time_ms(cs.solve_time_ms);
    st.iterations(cs.iterations);
    st.solver_status(cs.solver_status);
    const bool stale = static_cast<double>(now_ns - stamp) * 1e-9 > params_.odom_timeout_s;
    st.status_text(stale ? "odometry stale; " + cs.text : cs.text);
    st.fallback_used(cs.fallback_used);
    st.cost(cs.cost);
    st.current_target(plan_id_.empty() ? -1 : sq.current_index());
    st.targets_reached(plan_id_.empty() ? 0 : sq.reached());
    st.targets_total(plan_id_.empty() ? 0 : sq.total());
    st.mission_complete(!plan_id_.empty() && sq.complete());
    st.distance_to_target_m(sq.current() ? (*sq.current() - x->segment<3>(models::kP)).norm() : 0.0);
    st.validation_error_m(cs.validation_error_m);
    st.plan_request_id(plan_id_);
    status_->write(st);

    if (t >= next_path) {
      next_path = t + path_period;
      const auto path = controller_->predicted_path();
      if (!path.empty()) path_->write(convert::to_path(path, now_ns, now_ns, t));
    }
    const auto now = clock::now();
    if (next < now - std::chrono::milliseconds(50)) next = now;  // overran: skip, never race
    std::this_thread::sleep_until(next);
  }
}

}  // namespace vlrr::control
