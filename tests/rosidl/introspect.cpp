// Lists every field of every vlrr_msgs type through the C++ code rosidl generated, in the .msg
// form the stack generates from idl/ ("float64[3] position_m", "vlrr_msgs/PlanPoint[] targets"),
// one "TYPE Name" line before each type's fields. tests/rosidl/run.sh compiles it with
// types_includes.inc and types_calls.inc, the types it writes from `vlrr msgs export`.
#include <rosidl_typesupport_introspection_cpp/field_types.hpp>
#include <rosidl_typesupport_introspection_cpp/message_introspection.hpp>

#include <cstdio>
#include <string>

#include "types_includes.inc"

namespace {

namespace ti = rosidl_typesupport_introspection_cpp;

std::string primitive(uint8_t id) {
  switch (id) {
    case ti::ROS_TYPE_FLOAT: return "float32";
    case ti::ROS_TYPE_DOUBLE: return "float64";
    case ti::ROS_TYPE_BOOLEAN: return "bool";
    case ti::ROS_TYPE_OCTET: return "byte";
    case ti::ROS_TYPE_CHAR: return "char";
    case ti::ROS_TYPE_UINT8: return "uint8";
    case ti::ROS_TYPE_INT8: return "int8";
    case ti::ROS_TYPE_UINT16: return "uint16";
    case ti::ROS_TYPE_INT16: return "int16";
    case ti::ROS_TYPE_UINT32: return "uint32";
    case ti::ROS_TYPE_INT32: return "int32";
    case ti::ROS_TYPE_UINT64: return "uint64";
    case ti::ROS_TYPE_INT64: return "int64";
    case ti::ROS_TYPE_STRING: return "string";
    case ti::ROS_TYPE_WSTRING: return "wstring";
    default: return "unknown_type_" + std::to_string(id);
  }
}

// A value of the generated C++ type comes along: its size must be what introspection says.
template <class Msg>
void list(const char* name, const rosidl_message_type_support_t* ts, const Msg&) {
  const auto* m = static_cast<const ti::MessageMembers*>(ts->data);
  std::printf("TYPE %s\n", name);
  if (m->size_of_ != sizeof(Msg)) std::printf("SIZE_MISMATCH %zu %zu\n", m->size_of_, sizeof(Msg));
  for (uint32_t i = 0; i < m->member_count_; ++i) {
    const ti::MessageMember& f = m->members_[i];
    std::string type;
    if (f.type_id_ == ti::ROS_TYPE_MESSAGE) {
      const auto* nested = static_cast<const ti::MessageMembers*>(f.members_->data);
      std::string ns = nested->message_namespace_;  // "geometry_msgs::msg"
      type = ns.substr(0, ns.find("::")) + "/" + nested->message_name_;
    } else {
      type = primitive(f.type_id_);
      if (f.type_id_ == ti::ROS_TYPE_STRING && f.string_upper_bound_ > 0) type += "<=" + std::to_string(f.string_upper_bound_);
    }
    if (f.is_array_) {
      if (f.array_size_ == 0) type += "[]";
      else if (f.is_upper_bound_) type += "[<=" + std::to_string(f.array_size_) + "]";
      else type += "[" + std::to_string(f.array_size_) + "]";
    }
    std::printf("%s %s\n", type.c_str(), f.name_);
  }
}

}  // namespace

int main() {
#include "types_calls.inc"
  return 0;
}
