// The ROS 2 .msg form of the project's IDL types, generated from idl/ (never written by
// hand): what a ROS 2 interface package (ros2/vlrr_msgs) builds with rosidl, and what
// rosbag2 and Foxglove carry as a message definition (MCAP schema encoding `ros2msg`).
//
// Mapping: octet and uint8 -> uint8, boolean -> bool, char -> char, short/long/long long and
// their unsigned forms -> int16/int32/int64 and uint16/uint32/uint64, float/double ->
// float32/float64, string -> string; sequence<T> -> T[], sequence<T, N> -> T[<=N], T x[N] ->
// T[N]; a struct "pkg::msg::dds_::Name_" -> "pkg/Name". The constants of module
// "pkg::msg::Name_Constants" (ROS 2's IDL convention) become "TYPE NAME=VALUE" lines.
#pragma once

#include <string>
#include <vector>

#include "participants/lib/base/idl_schema.hpp"

namespace vlrr::idl {

// "vlrr_msgs::msg::dds_::MissionPlan_" -> "vlrr_msgs/MissionPlan"; "" when not of that form.
std::string msg_reference(const std::string& scoped_name);

// The .msg text of one struct: its constants, then a line per field. IdlError when the
// type is unknown or a field's type has no .msg form.
std::string ros_msg_text(const Schema& schema, const std::string& scoped_name);

// The full definition rosbag2 writes: the type's .msg text, then every struct it uses
// (transitively, first use first, once each), each after a line of 80 '=' and
// "MSG: pkg/Name".
std::string ros_msg_definition(const Schema& schema, const std::string& scoped_name);

// ros_msg_definition of a type the schema declares ("nav_msgs::msg::dds_::Odometry_"); "" for
// one it does not, or one without a .msg form (what a bag or a bridge carries as "unknown").
std::string known_definition(const Schema& schema, const std::string& scoped_name);

// The structs of one package ("vlrr_msgs::msg::dds_::..."), sorted.
std::vector<std::string> package_types(const Schema& schema, const std::string& package);

}  // namespace vlrr::idl
