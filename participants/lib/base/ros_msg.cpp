#include "participants/lib/base/ros_msg.hpp"

#include <functional>
#include <set>
#include <sstream>

namespace vlrr::idl {

namespace {

const char* prim_msg(Prim p) {
  switch (p) {
    case Prim::Bool: return "bool";
    case Prim::Octet: return "uint8";
    case Prim::Char: return "char";
    case Prim::Int8: return "int8";
    case Prim::UInt8: return "uint8";
    case Prim::Int16: return "int16";
    case Prim::UInt16: return "uint16";
    case Prim::Int32: return "int32";
    case Prim::UInt32: return "uint32";
    case Prim::Int64: return "int64";
    case Prim::UInt64: return "uint64";
    case Prim::Float: return "float32";
    case Prim::Double: return "float64";
    case Prim::String: return "string";
  }
  return "";
}

std::string type_msg(const Type& t, const std::string& where) {
  switch (t.kind) {
    case Type::Kind::Primitive: return prim_msg(t.prim);
    case Type::Kind::Struct: {
      const std::string r = msg_reference(t.struct_name);
      if (r.empty()) throw IdlError(where + ": type " + t.struct_name + " has no ROS 2 name (pkg::msg::dds_::Name_)");
      return r;
    }
    case Type::Kind::Sequence:
    case Type::Kind::Array: {
      if (!t.element || t.element->kind == Type::Kind::Sequence || t.element->kind == Type::Kind::Array)
        throw IdlError(where + ": nested sequences and arrays have no .msg form");
      const std::string e = type_msg(*t.element, where);
      if (t.kind == Type::Kind::Array) return e + "[" + std::to_string(t.length) + "]";
      return t.length == 0 ? e + "[]" : e + "[<=" + std::to_string(t.length) + "]";
    }
  }
  return "";
}

const Struct& find_struct(const Schema& schema, const std::string& scoped_name) {
  const Struct* s = schema.find(scoped_name);
  if (!s) throw IdlError("no IDL struct " + scoped_name);
  return *s;
}

// The structs a type uses, first use first.
void dependencies(const Schema& schema, const Type& t, std::vector<std::string>& out, std::set<std::string>& seen) {
  if (t.kind == Type::Kind::Struct) {
    if (!seen.insert(t.struct_name).second) return;
    out.push_back(t.struct_name);
    for (const Field& f : find_struct(schema, t.struct_name).fields) dependencies(schema, f.type, out, seen);
  } else if ((t.kind == Type::Kind::Sequence || t.kind == Type::Kind::Array) && t.element) {
    dependencies(schema, *t.element, out, seen);
  }
}

// ROS 2's rule for field and constant names (rosidl): a lowercase letter, then lowercase
// letters, digits and single underscores, not ending in one (constants: upper case).
bool valid_name(const std::string& n, bool constant) {
  if (n.empty() || n.back() == '_') return false;
  const auto letter = [constant](char c) { return constant ? (c >= 'A' && c <= 'Z') : (c >= 'a' && c <= 'z'); };
  if (!letter(n[0])) return false;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const char c = n[i];
    if (c == '_') {
      if (n[i - 1] == '_') return false;
    } else if (!letter(c) && !(c >= '0' && c <= '9')) {
      return false;
    }
  }
  return true;
}

}  // namespace

std::string msg_reference(const std::string& scoped_name) {
  const std::string mid = "::msg::dds_::";
  const auto at = scoped_name.find(mid);
  if (at == std::string::npos || at == 0) return "";
  std::string name = scoped_name.substr(at + mid.size());
  if (name.size() < 2 || name.back() != '_' || name.find("::") != std::string::npos) return "";
  name.pop_back();
  return scoped_name.substr(0, at) + "/" + name;
}

std::string ros_msg_text(const Schema& schema, const std::string& scoped_name) {
  const Struct& s = find_struct(schema, scoped_name);
  const std::string ref = msg_reference(scoped_name);
  if (ref.empty()) throw IdlError(scoped_name + " has no ROS 2 name (pkg::msg::dds_::Name_)");
  std::ostringstream o;
  const std::string pkg = ref.substr(0, ref.find('/'));
  const std::string module = pkg + "::msg::" + ref.substr(ref.find('/') + 1) + "_Constants";
  if (const auto* cs = schema.constants(module)) {
    for (const Constant& c : *cs) {
      if (!valid_name(c.name, true))
        throw IdlError(module + "::" + c.name + ": not a ROS 2 constant name (upper-case letters, digits, single underscores)");
      o << type_msg(c.type, scoped_name + "." + c.name) << " " << c.name << "=" << c.value << "\n";
    }
    if (!s.fields.empty()) o << "\n";
  }
  for (const Field& f : s.fields) {
    if (!valid_name(f.name, false))
      throw IdlError(scoped_name + "." + f.name +
                     ": not a ROS 2 field name (a lower-case letter, then lower-case letters, digits and single underscores)");
    o << type_msg(f.type, scoped_name + "." + f.name) << " " << f.name << "\n";
  }
  return o.str();
}

std::string ros_msg_definition(const Schema& schema, const std::string& scoped_name) {
  std::string out = ros_msg_text(schema, scoped_name);
  std::vector<std::string> deps;
  std::set<std::string> seen{scoped_name};
  for (const Field& f : find_struct(schema, scoped_name).fields) dependencies(schema, f.type, deps, seen);
  for (const std::string& d : deps) {
    out += std::string(80, '=') + "\nMSG: " + msg_reference(d) + "\n";
    out += ros_msg_text(schema, d);
  }
  return out;
}

std::vector<std::string> package_types(const Schema& schema, const std::string& package) {
  std::vector<std::string> out;
  const std::string prefix = package + "::msg::dds_::";
  for (const std::string& n : schema.names())
    if (n.rfind(prefix, 0) == 0 && !msg_reference(n).empty()) out.push_back(n);
  return out;
}

std::string known_definition(const Schema& schema, const std::string& scoped_name) {
  if (!schema.find(scoped_name)) return {};
  try {
    return ros_msg_definition(schema, scoped_name);
  } catch (const IdlError&) {
    return {};
  }
}

}  // namespace vlrr::idl
