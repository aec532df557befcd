#include "participants/lib/dds/convert.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace vlrr::convert {

builtin_interfaces::msg::dds_::Time_ to_time(int64_t ns) {
  builtin_interfaces::msg::dds_::Time_ t;
  int64_t s = ns / 1000000000LL;
  int64_t rem = ns % 1000000000LL;
  if (rem < 0) rem += 1000000000LL, --s;
  t.sec(static_cast<int32_t>(s));
  t.nanosec(static_cast<uint32_t>(rem));
  return t;
}

int64_t from_time(const builtin_interfaces::msg::dds_::Time_& t) {
  return static_cast<int64_t>(t.sec()) * 1000000000LL + static_cast<int64_t>(t.nanosec());
}

namespace {
Eigen::Quaterniond quat_of(const models::State& x) {
  Eigen::Quaterniond q(x[models::kQ], x[models::kQ + 1], x[models::kQ + 2], x[models::kQ + 3]);
  if (q.norm() < 1e-12) return Eigen::Quaterniond::Identity();
  return q.normalized();
}
void set_pose(geometry_msgs::msg::dds_::Pose_& p, const models::State& x) {
  const Eigen::Quaterniond q = quat_of(x);
  p.position().x(x[models::kP]);
  p.position().y(x[models::kP + 1]);
  p.position().z(x[models::kP + 2]);
  p.orientation().x(q.x());
  p.orientation().y(q.y());
  p.orientation().z(q.z());
  p.orientation().w(q.w());
}
}  // namespace

nav_msgs::msg::dds_::Odometry_ to_odometry(const models::State& x, int64_t stamp_ns) {
  nav_msgs::msg::dds_::Odometry_ m;
  m.header().stamp(to_time(stamp_ns));
  m.header().frame_id(kWorldFrame);
  m.child_frame_id(kBodyFrame);
  set_pose(m.pose().pose(), x);
  const Eigen::Vector3d v_B = quat_of(x).conjugate() * Eigen::Vector3d(x.segment<3>(models::kV));
  m.twist().twist().linear().x(v_B.x());
  m.twist().twist().linear().y(v_B.y());
  m.twist().twist().linear().z(v_B.z());
  m.twist().twist().angular().x(x[models::kW]);
  m.twist().twist().angular().y(x[models::kW + 1]);
  m.twist().twist().angular().z(x[models::kW + 2]);
  return m;
}

models::State from_odometry(const nav_msgs::msg::dds_::Odometry_& m) {
  models::State x;
  const auto& p = m.pose().pose();
  x[models::kP] = p.position().x();
  x[models::kP + 1] = p.position().y();
  x[models::kP + 2] = p.position().z();
  Eigen::Quaterniond q(p.orientation().w(), p.orientation().x(), p.orientation().y(), p.orientation().z());
  if (!(q.norm() > 1e-12)) q = Eigen::Quaterniond(std::nan(""), 0, 0, 0);  // keep garbage visible as NaN
  else q.normalize();
  x[models::kQ] = q.w();
  x[models::kQ + 1] = q.x();
  x[models::kQ + 2] = q.y();
  x[models::kQ + 3] = q.z();
  const auto& t = m.twist().twist();
  const Eigen::Vector3d v_W = q * Eigen::Vector3d(t.linear().x(), t.linear().y(), t.linear().z());
  x.segment<3>(models::kV) = v_W;
  x[models::kW] = t.angular().x();
  x[models::kW + 1] = t.angular().y();
  x[models::kW + 2] = t.angular().z();
  return x;
}

geometry_msgs::msg::dds_::PoseStamped_ to_pose_stamped(const models::State& x, int64_t stamp_ns) {
  geometry_msgs::msg::dds_::PoseStamped_ m;
  m.header().stamp(to_time(stamp_ns));
  m.header().frame_id(kWorldFrame);
  set_pose(m.pose(), x);
  return m;
}

vlrr_msgs::msg::dds_::MotorCommand_ to_motor_command(const models::Input& u, int64_t stamp_ns, uint64_t seq,
                                                     const std::string& source) {
  vlrr_msgs::msg::dds_::MotorCommand_ m;
  m.stamp(to_time(stamp_ns));
  m.seq(seq);
  m.source(source);
  for (int i = 0; i < 4; ++i) m.force_newton()[static_cast<std::size_t>(i)] = u[i];
  return m;
}

models::Input from_motor_command(const vlrr_msgs::msg::dds_::MotorCommand_& m) {
  models::Input u;
  for (int i = 0; i < 4; ++i) u[i] = m.force_newton()[static_cast<std::size_t>(i)];
  return u;
}

vlrr_msgs::msg::dds_::OperatorCommand_ to_operator_command(std::uint8_t command, int64_t stamp_ns,
                                                           const std::string& source, uint32_t seq) {
  vlrr_msgs::msg::dds_::OperatorCommand_ c;
  c.stamp(to_time(stamp_ns));
  c.command(command);
  c.source(source);
  c.seq(seq);
  return c;
}

vlrr_msgs::msg::dds_::Trajectory_ to_trajectory(const control::PlannedTrajectory& t, int64_t stamp_ns,
                                                const std::string& plan_id) {
  vlrr_msgs::msg::dds_::Trajectory_ m;
  m.stamp(to_time(stamp_ns));
  m.plan_id(plan_id);
  m.id(t.id);
  m.status(t.ok ? vlrr_msgs::msg::Trajectory_Constants::STATUS_OK : vlrr_msgs::msg::Trajectory_Constants::STATUS_NO_PLAN);
  m.reason(t.status);
  m.planned_s(t.planned_s);
  const std::size_t n = std::min({t.t_s.size(), t.x.size(), t.u.size()});
  m.points().resize(t.ok ? n : 0);
  for (std::size_t i = 0; i < m.points().size(); ++i) {
    vlrr_msgs::msg::dds_::TrajectoryPoint_& p = m.points()[i];
    const models::State& x = t.x[i];
    p.time_from_start_s(t.t_s[i]);
    p.position_m({x[models::kP], x[models::kP + 1], x[models::kP + 2]});
    p.velocity_mps({x[models::kV], x[models::kV + 1], x[models::kV + 2]});
    p.orientation({x[models::kQ], x[models::kQ + 1], x[models::kQ + 2], x[models::kQ + 3]});
    p.angular_velocity_rps({x[models::kW], x[models::kW + 1], x[models::kW + 2]});
    p.force_newton({t.u[i][0], t.u[i][1], t.u[i][2], t.u[i][3]});
  }
  return m;
}

control::PlannedTrajectory from_trajectory(const vlrr_msgs::msg::dds_::Trajectory_& m) {
  control::PlannedTrajectory t;
  t.id = m.id();
  t.planned_s = m.planned_s();
  t.status = m.reason();
  t.ok = false;
  if (m.status() != vlrr_msgs::msg::Trajectory_Constants::STATUS_OK) {
    if (t.status.empty()) t.status = "status " + std::to_string(static_cast<int>(m.status()));
    return t;
  }
  if (m.points().size() < 2) {
    t.status = "fewer than 2 points";
    return t;
  }
  for (std::size_t i = 0; i < m.points().size(); ++i) {
    const auto& p = m.points()[i];
    models::State x;
    x << p.position_m()[0], p.position_m()[1], p.position_m()[2], p.velocity_mps()[0], p.velocity_mps()[1],
        p.velocity_mps()[2], p.orientation()[0], p.orientation()[1], p.orientation()[2], p.orientation()[3],
        p.angular_velocity_rps()[0], p.angular_velocity_rps()[1], p.angular_velocity_rps()[2];
    const models::Input u(p.force_newton()[0], p.force_newton()[1], p.force_newton()[2], p.force_newton()[3]);
    const double ts = p.time_from_start_s();
    if (!x.allFinite() || !u.allFinite() || !std::isfinite(ts) || (i > 0 && !(ts > t.t_s.back()))) {
      t = control::PlannedTrajectory{};
      t.id = m.id();
      t.ok = false;
      t.status = "point " + std::to_string(i) + ": non-finite or not after the previous";
      return t;
    }
    t.t_s.push_back(ts);
    t.x.push_back(x);
    t.u.push_back(u);
  }
  t.ok = true;
  t.status.clear();
  return t;
}

control::Mission to_mission(const vlrr_msgs::msg::dds_::MissionPlan_& plan, const world::ArenaBox& arena) {
  control::Mission m;
  m.request_id = plan.request_id();
  m.arena = arena;
  for (const auto& t : plan.targets())
    m.targets_W.emplace_back(t.position().x(), t.position().y(), plan.flight_altitude_m());
  for (const auto& o : plan.obstacles()) {
    world::Obstacle ob;
    ob.x_m = o.position().x();
    ob.y_m = o.position().y();
    ob.radius_m = o.radius_m();
    ob.height_m = o.height_m();
    m.obstacles.push_back(ob);
  }
  return m;
}

nav_msgs::msg::dds_::Path_ to_path(const std::vector<control::PathPoint>& path, int64_t stamp_ns, int64_t t0_ns,
                                   double t0_s) {
  nav_msgs::msg::dds_::Path_ m;
  m.header().stamp(to_time(stamp_ns));
  m.header().frame_id(kWorldFrame);
  for (const auto& pp : path) {
    geometry_msgs::msg::dds_::PoseStamped_ ps;
    ps.header().stamp(to_time(t0_ns + static_cast<int64_t>((pp.t_s - t0_s) * 1e9)));
    ps.header().frame_id(kWorldFrame);
    ps.pose().position().x(pp.p_W.x());
    ps.pose().position().y(pp.p_W.y());
    ps.pose().position().z(pp.p_W.z());
    ps.pose().orientation().w(pp.q_WB[0]);
    ps.pose().orientation().x(pp.q_WB[1]);
    ps.pose().orientation().y(pp.q_WB[2]);
    ps.pose().orientation().z(pp.q_WB[3]);
    m.poses().push_back(ps);
  }
  return m;
}

}  // namespace vlrr::convert
