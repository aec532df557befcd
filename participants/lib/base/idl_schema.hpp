// A reader of the project's IDL files at run time, and a decoder from CDR bytes to YAML
// driven by it: how `vlrr topic echo` and `vlrr bag` print any type of idl/ without code
// per type. Handles the IDL subset the project and ROS 2 use: modules, structs, the
// primitive types (IDL and ROS spellings), strings, bounded and unbounded sequences,
// fixed arrays, nested and scoped type names, and constants (kept by module, for the ROS 2
// .msg form: participants/lib/base/ros_msg.hpp). No DDS in here.
//
// CDR layout (XCDR1, OMG CDR): a 4-byte encapsulation header (00 01 = little-endian,
// 00 00 = big-endian), then each primitive aligned to its size (8 at most) counted from
// the byte after the header; strings are a uint32 length including the NUL, then bytes;
// sequences a uint32 count, then elements; arrays only their elements.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace vlrr::idl {

// Bad IDL text or bad CDR bytes: the message names the file and line, or the field and offset.
class IdlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Prim { Bool, Octet, Char, Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float, Double, String };

struct Type {
  enum class Kind { Primitive, Struct, Sequence, Array } kind = Kind::Primitive;
  Prim prim = Prim::Int32;                // Primitive
  std::string struct_name;                // Struct: fully scoped ("std_msgs::msg::dds_::Header_")
  std::shared_ptr<Type> element;          // Sequence, Array
  std::size_t length = 0;                 // Array: element count; Sequence: bound (0: unbounded)
};

struct Field {
  std::string name;
  Type type;
};

struct Struct {
  std::string name;  // fully scoped
  std::vector<Field> fields;
};

// `const <type> NAME = VALUE;` of a module ("vlrr_msgs::msg::MissionPlan_Constants").
struct Constant {
  Type type;
  std::string name;
  std::string value;  // as written (a number or a literal)
};

class Schema {
 public:
  // Adds every struct of one IDL text; `file` names it in errors.
  void parse(const std::string& text, const std::string& file);
  // Every IDL file of the project (compiled into the program).
  static const Schema& builtin();

  const Struct* find(const std::string& scoped_name) const;
  // True when every named type that a struct uses is defined.
  bool complete() const { return resolved_; }
  std::vector<std::string> names() const;
  // The constants of a module (scoped, without a trailing "::"); nullptr when it has none.
  const std::vector<Constant>* constants(const std::string& module) const;

  // CDR payload (with its 4-byte encapsulation header) of `type_name` to a YAML node.
  // Sequences/arrays longer than max_elements print as "<sequence of N elements>" (0: all).
  YAML::Node decode(const std::string& type_name, const uint8_t* data, std::size_t size,
                    std::size_t max_elements = 0) const;
  // A YAML value of `type_name` (absent fields: zero, empty) CDR-encoded little-endian,
  // header included; unknown fields and wrong shapes are an IdlError naming the field.
  std::vector<uint8_t> encode(const std::string& type_name, const YAML::Node& value) const;
  // A sample of `type_name` with every field set to a distinct value derived from `seed`
  // (sequences get `seq_len` elements): for round-trip tests of the generated types.
  YAML::Node example(const std::string& type_name, uint32_t seed = 1, std::size_t seq_len = 2) const;

 private:
  void resolve_all();
  std::map<std::string, Struct> structs_;
  std::map<std::string, Type> typedefs_;
  std::map<std::string, std::vector<Constant>> constants_;
  bool resolved_ = true;
  friend class Parser;
};

// YAML text like `ros2 topic echo` prints for one sample.
std::string to_yaml_text(const YAML::Node& node);

}  // namespace vlrr::idl
