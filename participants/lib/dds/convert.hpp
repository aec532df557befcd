// Conversions between the IDL types on the wire and the domain types of the libraries.
// Frames (ARCHITECTURE.md): world x, y horizontal, z up; quaternion (w, x, y, z) in the
// model, (x, y, z, w) in geometry_msgs. nav_msgs/Odometry's twist is in the child (body)
// frame, as ROS specifies; the model's velocity is in the world frame.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "builtin_interfaces/msg/Time.h"
#include "geometry_msgs/msg/PoseStamped.h"
#include "models/quadrotor.hpp"
#include "nav_msgs/msg/Odometry.h"
#include "nav_msgs/msg/Path.h"
#include "participants/lib/control/control.hpp"
#include "vlrr_msgs/msg/MissionPlan.h"
#include "vlrr_msgs/msg/MotorCommand.h"
#include "vlrr_msgs/msg/OperatorCommand.h"
#include "vlrr_msgs/msg/Trajectory.h"

namespace vlrr::convert {

inline constexpr const char* kWorldFrame = "world";
inline constexpr const char* kBodyFrame = "base_link";

builtin_interfaces::msg::dds_::Time_ to_time(int64_t ns);
int64_t from_time(const builtin_interfaces::msg::dds_::Time_& t);

// State -> Odometry (pose in world, twist rotated into the body frame).
nav_msgs::msg::dds_::Odometry_ to_odometry(const models::State& x, int64_t stamp_ns);
// Odometry -> State (velocity rotated back into the world frame; quaternion normalised).
models::State from_odometry(const nav_msgs::msg::dds_::Odometry_& m);
geometry_msgs::msg::dds_::PoseStamped_ to_pose_stamped(const models::State& x, int64_t stamp_ns);

vlrr_msgs::msg::dds_::MotorCommand_ to_motor_command(const models::Input& u, int64_t stamp_ns, uint64_t seq,
                                                     const std::string& source);
models::Input from_motor_command(const vlrr_msgs::msg::dds_::MotorCommand_& m);
// An operator's command (vlrr_msgs/OperatorCommand_Constants: HEARTBEAT, HOLD, ... DISARM).
vlrr_msgs::msg::dds_::OperatorCommand_ to_operator_command(std::uint8_t command, int64_t stamp_ns,
                                                           const std::string& source, uint32_t seq);

// A controller's planned trajectory, and back. from_trajectory: an empty, not-ok
// trajectory (status says why) when the message is not STATUS_OK, has fewer than 2 points
// or non-finite or non-increasing times.
vlrr_msgs::msg::dds_::Trajectory_ to_trajectory(const control::PlannedTrajectory& t, int64_t stamp_ns,
                                                const std::string& plan_id);
control::PlannedTrajectory from_trajectory(const vlrr_msgs::msg::dds_::Trajectory_& m);

// The plan's targets (at the plan's flight altitude) and obstacles, for a controller.
control::Mission to_mission(const vlrr_msgs::msg::dds_::MissionPlan_& plan, const world::ArenaBox& arena);
nav_msgs::msg::dds_::Path_ to_path(const std::vector<control::PathPoint>& path, int64_t stamp_ns,
                                   int64_t t0_ns, double t0_s);

}  // namespace vlrr::convert
