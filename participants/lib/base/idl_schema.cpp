#include "participants/lib/base/idl_schema.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <sstream>

namespace vlrr::idl {

// ---------------------------------------------------------------------------------------
// Tokenizer and parser

namespace {

struct Token {
  std::string text;
  int line = 0;
};

std::vector<Token> tokenize(const std::string& src, const std::string& file) {
  std::vector<Token> out;
  int line = 1;
  std::size_t i = 0;
  bool line_start = true;
  while (i < src.size()) {
    const char c = src[i];
    if (c == '\n') {
      ++line;
      ++i;
      line_start = true;
      continue;
    }
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
      continue;
    }
    if (line_start && c == '#') {  // preprocessor line: skipped (every file is loaded anyway)
      while (i < src.size() && src[i] != '\n') ++i;
      continue;
    }
    line_start = false;
    if (c == '/' && i + 1 < src.size() && src[i + 1] == '/') {
      while (i < src.size() && src[i] != '\n') ++i;
      continue;
    }
    if (c == '/' && i + 1 < src.size() && src[i + 1] == '*') {
      const std::size_t end = src.find("*/", i + 2);
      if (end == std::string::npos) throw IdlError(file + ":" + std::to_string(line) + ": unterminated comment");
      for (std::size_t k = i; k < end; ++k)
        if (src[k] == '\n') ++line;
      i = end + 2;
      continue;
    }
    if (c == '"') {
      std::size_t k = i + 1;
      while (k < src.size() && src[k] != '"') k += (src[k] == '\\') ? 2 : 1;
      if (k >= src.size()) throw IdlError(file + ":" + std::to_string(line) + ": unterminated string");
      out.push_back({src.substr(i, k + 1 - i), line});
      i = k + 1;
      continue;
    }
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':' || c == '.' || c == '-') {
      std::size_t k = i;
      while (k < src.size() && (std::isalnum(static_cast<unsigned char>(src[k])) || src[k] == '_' || src[k] == ':' ||
                                src[k] == '.' || (k == i && src[k] == '-')))
        ++k;
      out.push_back({src.substr(i, k - i), line});
      i = k;
      continue;
    }
    out.push_back({std::string(1, c), line});
    ++i;
  }
  return out;
}

const std::map<std::string, Prim>& prim_names() {
  static const std::map<std::string, Prim> m = {
      {"boolean", Prim::Bool},   {"bool", Prim::Bool},         {"octet", Prim::Octet},   {"byte", Prim::Octet},
      {"char", Prim::Char},      {"int8", Prim::Int8},         {"uint8", Prim::UInt8},   {"short", Prim::Int16},
      {"int16", Prim::Int16},    {"uint16", Prim::UInt16},     {"int32", Prim::Int32},   {"uint32", Prim::UInt32},
      {"int64", Prim::Int64},    {"uint64", Prim::UInt64},     {"float", Prim::Float},   {"double", Prim::Double},
      {"float32", Prim::Float},  {"float64", Prim::Double},    {"string", Prim::String},
  };
  return m;
}

}  // namespace

class Parser {
 public:
  Parser(Schema& schema, const std::string& text, std::string file)
      : schema_(schema), toks_(tokenize(text, file)), file_(std::move(file)) {}

  void run() {
    definitions("");
    if (pos_ < toks_.size()) fail("unexpected '" + toks_[pos_].text + "'");
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    const int line = pos_ < toks_.size() ? toks_[pos_].line : (toks_.empty() ? 1 : toks_.back().line);
    throw IdlError(file_ + ":" + std::to_string(line) + ": " + what);
  }
  bool at_end() const { return pos_ >= toks_.size(); }
  const std::string& peek() const {
    static const std::string empty;
    return at_end() ? empty : toks_[pos_].text;
  }
  std::string next() {
    if (at_end()) fail("unexpected end of file");
    return toks_[pos_++].text;
  }
  void expect(const std::string& t) {
    if (peek() != t) fail("expected '" + t + "', got '" + (at_end() ? std::string("end of file") : peek()) + "'");
    ++pos_;
  }
  static bool is_ident(const std::string& s) {
    if (s.empty()) return false;
    for (char c : s)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':')) return false;
    return !std::isdigit(static_cast<unsigned char>(s[0]));
  }
  std::string ident() {
    const std::string s = next();
    if (!is_ident(s)) fail("expected a name, got '" + s + "'");
    return s;
  }
  std::size_t number() {
    const std::string s = next();
    char* end = nullptr;
    const unsigned long long v = std::strtoull(s.c_str(), &end, 0);
    if (s.empty() || *end != '\0' || v > (1ULL << 31)) fail("expected a size, got '" + s + "'");
    return static_cast<std::size_t>(v);
  }
  void annotations() {
    while (peek() == "@") {
      ++pos_;
      ident();
      if (peek() == "(") {
        int depth = 0;
        do {
          const std::string t = next();
          if (t == "(") ++depth;
          if (t == ")") --depth;
        } while (depth > 0);
      }
    }
  }

  void definitions(const std::string& scope) {
    while (!at_end() && peek() != "}") {
      annotations();
      const std::string kw = next();
      if (kw == "module") {
        const std::string name = ident();
        expect("{");
        definitions(scope + name + "::");
        expect("}");
        expect(";");
      } else if (kw == "struct") {
        structure(scope);
      } else if (kw == "const") {
        Constant c;
        c.type = type(scope);
        c.name = ident();
        expect("=");
        while (!at_end() && peek() != ";") c.value += next();
        expect(";");
        const std::string module = scope.size() >= 2 ? scope.substr(0, scope.size() - 2) : scope;
        schema_.constants_[module].push_back(std::move(c));
      } else if (kw == "typedef") {
        Type t = type(scope);
        const std::string name = ident();
        while (peek() == "[") t = array_of(t);
        expect(";");
        schema_.typedefs_[scope + name] = t;
      } else {
        fail("unsupported IDL construct '" + kw + "' (this reader handles module, struct, typedef and const)");
      }
    }
  }

  Type array_of(const Type& inner) {
    expect("[");
    Type a;
    a.kind = Type::Kind::Array;
    a.length = number();
    expect("]");
    a.element = std::make_shared<Type>(inner);
    return a;
  }

  void structure(const std::string& scope) {
    Struct s;
    s.name = scope + ident();
    if (peek() == ";") {  // forward declaration
      ++pos_;
      return;
    }
    expect("{");
    while (peek() != "}") {
      annotations();
      if (peek() == "}") break;
      Type t = type(scope);
      for (;;) {
        Field f;
        f.name = ident();
        f.type = t;
        // Dimensions apply outermost first: a[2][3] is an array of 2 arrays of 3.
        std::vector<std::size_t> dims;
        while (peek() == "[") {
          ++pos_;
          dims.push_back(number());
          expect("]");
        }
        for (auto d = dims.rbegin(); d != dims.rend(); ++d) {
          Type a;
          a.kind = Type::Kind::Array;
          a.length = *d;
          a.element = std::make_shared<Type>(f.type);
          f.type = a;
        }
        s.fields.push_back(std::move(f));
        if (peek() == ",") {
          ++pos_;
          continue;
        }
        break;
      }
      expect(";");
    }
    expect("}");
    expect(";");
    schema_.structs_[s.name] = std::move(s);
  }

  Type type(const std::string& scope) {
    std::string w = next();
    Type t;
    if (w == "unsigned") {
      const std::string a = next();
      if (a == "short") {
        t.prim = Prim::UInt16;
      } else if (a == "long") {
        t.prim = Prim::UInt32;
        if (peek() == "long") {
          ++pos_;
          t.prim = Prim::UInt64;
        }
      } else {
        fail("expected short or long after unsigned");
      }
      return t;
    }
    if (w == "long") {
      t.prim = Prim::Int32;
      if (peek() == "long") {
        ++pos_;
        t.prim = Prim::Int64;
      } else if (peek() == "double") {
        fail("long double is not supported");
      }
      return t;
    }
    if (w == "sequence") {
      expect("<");
      Type inner = type(scope);
      t.kind = Type::Kind::Sequence;
      t.element = std::make_shared<Type>(inner);
      if (peek() == ",") {
        ++pos_;
        t.length = number();
      }
      expect(">");
      return t;
    }
    if (w == "string") {
      t.prim = Prim::String;
      if (peek() == "<") {
        ++pos_;
        number();
        expect(">");
      }
      return t;
    }
    if (w == "wstring" || w == "wchar") fail("wide strings are not supported");
    auto p = prim_names().find(w);
    if (p != prim_names().end()) {
      t.prim = p->second;
      return t;
    }
    if (!is_ident(w)) fail("expected a type, got '" + w + "'");
    // A named type: resolved against this scope and its parents once every file is read.
    t.kind = Type::Kind::Struct;
    t.struct_name = scope + "|" + w;
    return t;
  }

 private:
  Schema& schema_;
  std::vector<Token> toks_;
  std::string file_;
  std::size_t pos_ = 0;
};

void Schema::parse(const std::string& text, const std::string& file) {
  Parser p(*this, text, file);
  p.run();
  resolve_all();
}

void Schema::resolve_all() {
  const auto& td = typedefs_;
  std::function<void(Type&, const std::string&, int)> resolve = [&](Type& t, const std::string& where, int depth) {
    if (depth > 32) throw IdlError(where + ": type nesting too deep or recursive");
    if (t.element) {
      auto copy = std::make_shared<Type>(*t.element);
      resolve(*copy, where, depth + 1);
      t.element = copy;
    }
    if (t.kind != Type::Kind::Struct) return;
    const auto bar = t.struct_name.find('|');
    if (bar == std::string::npos) return;
    std::string scope = t.struct_name.substr(0, bar);
    std::string name = t.struct_name.substr(bar + 1);
    if (name.rfind("::", 0) == 0) {
      name = name.substr(2);
      scope.clear();
    }
    for (;;) {
      const std::string cand = scope + name;
      if (structs_.count(cand)) {
        t.struct_name = cand;
        return;
      }
      auto it = td.find(cand);
      if (it != td.end()) {
        t = it->second;
        resolve(t, where, depth + 1);
        return;
      }
      if (scope.empty()) break;
      // drop the innermost module: "a::b::" -> "a::"
      const auto cut = scope.rfind("::", scope.size() - 3);
      scope = (cut == std::string::npos) ? std::string() : scope.substr(0, cut + 2);
    }
    // Unknown for now (its file may come later): leave it unresolved.
  };
  bool all = true;
  for (auto& kv : structs_) {
    for (auto& f : kv.second.fields) {
      resolve(f.type, kv.first + "." + f.name, 0);
      std::function<bool(const Type&)> unresolved = [&](const Type& t) -> bool {
        if (t.element) return unresolved(*t.element);
        return t.kind == Type::Kind::Struct && t.struct_name.find('|') != std::string::npos;
      };
      if (unresolved(f.type)) all = false;
    }
  }
  resolved_ = all;
}

const Struct* Schema::find(const std::string& scoped_name) const {
  auto it = structs_.find(scoped_name);
  return it == structs_.end() ? nullptr : &it->second;
}

const std::vector<Constant>* Schema::constants(const std::string& module) const {
  const auto it = constants_.find(module);
  return it == constants_.end() ? nullptr : &it->second;
}

std::vector<std::string> Schema::names() const {
  std::vector<std::string> n;
  for (const auto& kv : structs_) n.push_back(kv.first);
  return n;
}

// ---------------------------------------------------------------------------------------
// CDR decoding

namespace {

class CdrIn {
 public:
  CdrIn(const uint8_t* d, std::size_t n) : d_(d), n_(n) {
    if (n < 4) throw IdlError("CDR payload of " + std::to_string(n) + " bytes has no encapsulation header");
    if (d[0] != 0 || (d[1] != 0 && d[1] != 1))
      throw IdlError("unsupported CDR encapsulation " + hex(d[0]) + " " + hex(d[1]) +
                     " (plain CDR 00 00 or 00 01 expected)");
    little_ = d[1] == 1;
    pos_ = 4;
  }
  static std::string hex(uint8_t b) {
    static const char* h = "0123456789abcdef";
    return std::string{h[b >> 4], h[b & 15]};
  }
  void align(std::size_t a, const std::string& field) {
    const std::size_t rel = pos_ - 4;
    const std::size_t pad = (a - rel % a) % a;
    need(pad, field);
    pos_ += pad;
  }
  void need(std::size_t k, const std::string& field) const {
    if (k > n_ - pos_)
      throw IdlError("CDR payload truncated at byte " + std::to_string(pos_) + " reading " + field + " (" +
                     std::to_string(n_) + " bytes in all)");
  }
  template <class T>
  T read(const std::string& field) {
    align(sizeof(T) > 8 ? 8 : sizeof(T), field);
    need(sizeof(T), field);
    uint8_t b[sizeof(T)];
    std::memcpy(b, d_ + pos_, sizeof(T));
    if (!little_)
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    T v;
    std::memcpy(&v, b, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string read_string(const std::string& field) {
    const uint32_t len = read<uint32_t>(field);
    if (len == 0) return {};  // some writers send 0 for the empty string
    need(len, field);
    std::string s(reinterpret_cast<const char*>(d_ + pos_), len - 1);
    pos_ += len;
    return s;
  }
  std::size_t remaining() const { return n_ - pos_; }
  std::size_t pos() const { return pos_; }

 private:
  const uint8_t* d_;
  std::size_t n_;
  std::size_t pos_ = 0;
  bool little_ = true;
};

YAML::Node prim_node(Prim p, CdrIn& in, const std::string& field) {
  switch (p) {
    case Prim::Bool: return YAML::Node(in.read<uint8_t>(field) != 0);
    case Prim::Octet:
    case Prim::UInt8: return YAML::Node(static_cast<unsigned>(in.read<uint8_t>(field)));
    case Prim::Char: return YAML::Node(std::string(1, static_cast<char>(in.read<uint8_t>(field))));
    case Prim::Int8: return YAML::Node(static_cast<int>(in.read<int8_t>(field)));
    case Prim::Int16: return YAML::Node(in.read<int16_t>(field));
    case Prim::UInt16: return YAML::Node(in.read<uint16_t>(field));
    case Prim::Int32: return YAML::Node(in.read<int32_t>(field));
    case Prim::UInt32: return YAML::Node(in.read<uint32_t>(field));
    case Prim::Int64: return YAML::Node(static_cast<long long>(in.read<int64_t>(field)));
    case Prim::UInt64: return YAML::Node(static_cast<unsigned long long>(in.read<uint64_t>(field)));
    case Prim::Float: return YAML::Node(static_cast<double>(in.read<float>(field)));
    case Prim::Double: return YAML::Node(in.read<double>(field));
    case Prim::String: return YAML::Node(in.read_string(field));
  }
  return {};
}

}  // namespace

YAML::Node Schema::decode(const std::string& type_name, const uint8_t* data, std::size_t size,
                          std::size_t max_elements) const {
  const Struct* root = find(type_name);
  if (!root) throw IdlError("unknown type '" + type_name + "' (not in the IDL files read)");
  CdrIn in(data, size);
  std::function<YAML::Node(const Type&, const std::string&, int)> value;
  std::function<YAML::Node(const Struct&, const std::string&, int)> structure = [&](const Struct& s,
                                                                                    const std::string& path,
                                                                                    int depth) {
    if (depth > 32) throw IdlError(path + ": nesting too deep");
    YAML::Node n(YAML::NodeType::Map);
    for (const auto& f : s.fields) n[f.name] = value(f.type, path.empty() ? f.name : path + "." + f.name, depth + 1);
    return n;
  };
  auto elements = [&](const Type& elem, std::size_t count, const std::string& path, int depth) {
    // Each element takes at least one byte: a count beyond the bytes left is a corrupt payload.
    if (count > in.remaining() && !(elem.kind == Type::Kind::Array && elem.length == 0))
      throw IdlError(path + ": " + std::to_string(count) + " elements cannot fit in the " +
                     std::to_string(in.remaining()) + " bytes left");
    YAML::Node seq(YAML::NodeType::Sequence);
    const bool elide = max_elements > 0 && count > max_elements;
    for (std::size_t i = 0; i < count; ++i) {
      YAML::Node e = value(elem, path + "[" + std::to_string(i) + "]", depth + 1);
      if (!elide) seq.push_back(e);
    }
    if (elide) return YAML::Node("<sequence of " + std::to_string(count) + " elements>");
    return seq;
  };
  value = [&](const Type& t, const std::string& path, int depth) -> YAML::Node {
    switch (t.kind) {
      case Type::Kind::Primitive: return prim_node(t.prim, in, path);
      case Type::Kind::Struct: {
        const Struct* s = find(t.struct_name);
        if (!s) throw IdlError(path + ": type '" + t.struct_name + "' is not defined");
        return structure(*s, path, depth);
      }
      case Type::Kind::Sequence: {
        const uint32_t count = in.read<uint32_t>(path);
        if (t.length && count > t.length)
          throw IdlError(path + ": " + std::to_string(count) + " elements exceed the bound " + std::to_string(t.length));
        return elements(*t.element, count, path, depth);
      }
      case Type::Kind::Array: return elements(*t.element, t.length, path, depth);
    }
    return {};
  };
  return structure(*root, "", 0);
}

// ---------------------------------------------------------------------------------------
// CDR encoding (little-endian)

namespace {

class CdrOut {
 public:
  CdrOut() : b_{0x00, 0x01, 0x00, 0x00} {}
  void align(std::size_t a) {
    while ((b_.size() - 4) % a) b_.push_back(0);
  }
  template <class T>
  void write(T v) {
    align(sizeof(T));
    uint8_t raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));
    b_.insert(b_.end(), raw, raw + sizeof(T));
  }
  void write_string(const std::string& s) {
    write<uint32_t>(static_cast<uint32_t>(s.size() + 1));
    b_.insert(b_.end(), s.begin(), s.end());
    b_.push_back(0);
  }
  std::vector<uint8_t> take() { return std::move(b_); }

 private:
  std::vector<uint8_t> b_;
};

template <class T>
T scalar_as(const YAML::Node& n, const std::string& path) {
  if (!n.IsDefined() || n.IsNull()) return T{};
  if (!n.IsScalar()) throw IdlError(path + ": expected a single value");
  T v{};
  if (!YAML::convert<T>::decode(n, v)) throw IdlError(path + ": cannot read '" + n.Scalar() + "' as this field's type");
  return v;
}

void encode_prim(Prim p, const YAML::Node& n, CdrOut& out, const std::string& path) {
  switch (p) {
    case Prim::Bool: out.write<uint8_t>(scalar_as<bool>(n, path) ? 1 : 0); break;
    case Prim::Octet:
    case Prim::UInt8: {
      const int v = scalar_as<int>(n, path);
      if (v < 0 || v > 255) throw IdlError(path + ": " + std::to_string(v) + " does not fit an octet");
      out.write<uint8_t>(static_cast<uint8_t>(v));
      break;
    }
    case Prim::Char: {
      const std::string s = scalar_as<std::string>(n, path);
      out.write<uint8_t>(s.empty() ? 0 : static_cast<uint8_t>(s[0]));
      break;
    }
    case Prim::Int8: out.write<int8_t>(static_cast<int8_t>(scalar_as<int>(n, path))); break;
    case Prim::Int16: out.write<int16_t>(scalar_as<int16_t>(n, path)); break;
    case Prim::UInt16: out.write<uint16_t>(scalar_as<uint16_t>(n, path)); break;
    case Prim::Int32: out.write<int32_t>(scalar_as<int32_t>(n, path)); break;
    case Prim::UInt32: out.write<uint32_t>(scalar_as<uint32_t>(n, path)); break;
    case Prim::Int64: out.write<int64_t>(scalar_as<long long>(n, path)); break;
    case Prim::UInt64: out.write<uint64_t>(scalar_as<unsigned long long>(n, path)); break;
    case Prim::Float: out.write<float>(static_cast<float>(scalar_as<double>(n, path))); break;
    case Prim::Double: out.write<double>(scalar_as<double>(n, path)); break;
    case Prim::String: out.write_string(scalar_as<std::string>(n, path)); break;
  }
}

}  // namespace

std::vector<uint8_t> Schema::encode(const std::string& type_name, const YAML::Node& value) const {
  const Struct* root = find(type_name);
  if (!root) throw IdlError("unknown type '" + type_name + "' (not in the IDL files read)");
  CdrOut out;
  std::function<void(const Type&, const YAML::Node&, const std::string&)> put;
  std::function<void(const Struct&, const YAML::Node&, const std::string&)> structure =
      [&](const Struct& s, const YAML::Node& n, const std::string& path) {
        if (n.IsDefined() && !n.IsNull() && !n.IsMap()) throw IdlError(path + ": expected a map");
        if (n.IsMap()) {
          for (const auto& kv : n) {
            const std::string k = kv.first.as<std::string>();
            bool known = false;
            for (const auto& f : s.fields) known = known || f.name == k;
            if (!known) throw IdlError((path.empty() ? k : path + "." + k) + ": no such field in " + s.name);
          }
        }
        for (const auto& f : s.fields) {
          // A missing key yields yaml-cpp's invalid node: use a plain null node instead.
          const YAML::Node child = (n.IsMap() && n[f.name].IsDefined()) ? n[f.name] : YAML::Node();
          put(f.type, child, path.empty() ? f.name : path + "." + f.name);
        }
      };
  put = [&](const Type& t, const YAML::Node& n, const std::string& path) {
    switch (t.kind) {
      case Type::Kind::Primitive: encode_prim(t.prim, n, out, path); return;
      case Type::Kind::Struct: {
        const Struct* s = find(t.struct_name);
        if (!s) throw IdlError(path + ": type '" + t.struct_name + "' is not defined");
        structure(*s, n, path);
        return;
      }
      case Type::Kind::Sequence: {
        const std::size_t count = n.IsSequence() ? n.size() : 0;
        if (n.IsDefined() && !n.IsNull() && !n.IsSequence()) throw IdlError(path + ": expected a list");
        if (t.length && count > t.length) throw IdlError(path + ": more elements than the bound");
        out.write<uint32_t>(static_cast<uint32_t>(count));
        for (std::size_t i = 0; i < count; ++i) put(*t.element, n[i], path + "[" + std::to_string(i) + "]");
        return;
      }
      case Type::Kind::Array: {
        if (n.IsDefined() && !n.IsNull() && (!n.IsSequence() || n.size() != t.length))
          throw IdlError(path + ": expected a list of " + std::to_string(t.length) + " values");
        for (std::size_t i = 0; i < t.length; ++i)
          put(*t.element, n.IsSequence() ? n[i] : YAML::Node(), path + "[" + std::to_string(i) + "]");
        return;
      }
    }
  };
  structure(*root, value, "");
  return out.take();
}

YAML::Node Schema::example(const std::string& type_name, uint32_t seed, std::size_t seq_len) const {
  const Struct* root = find(type_name);
  if (!root) throw IdlError("unknown type '" + type_name + "' (not in the IDL files read)");
  uint32_t counter = seed;
  std::function<YAML::Node(const Type&, int)> make;
  std::function<YAML::Node(const Struct&, int)> structure = [&](const Struct& s, int depth) {
    YAML::Node n(YAML::NodeType::Map);
    for (const auto& f : s.fields) n[f.name] = make(f.type, depth + 1);
    return n;
  };
  make = [&](const Type& t, int depth) -> YAML::Node {
    if (depth > 32) throw IdlError(type_name + ": nesting too deep");
    const uint32_t k = counter++;
    switch (t.kind) {
      case Type::Kind::Primitive:
        switch (t.prim) {
          case Prim::Bool: return YAML::Node(k % 2 == 1);
          case Prim::Octet:
          case Prim::UInt8:
          case Prim::Char: return t.prim == Prim::Char ? YAML::Node(std::string(1, static_cast<char>('a' + k % 26)))
                                                       : YAML::Node(k % 251);
          case Prim::Int8: return YAML::Node(static_cast<int>(k % 127) - 60);
          case Prim::Int16:
          case Prim::Int32:
          case Prim::Int64: return YAML::Node(-static_cast<int>(k % 30000) - 1);
          case Prim::UInt16:
          case Prim::UInt32:
          case Prim::UInt64: return YAML::Node(k % 60000 + 1);
          case Prim::Float: return YAML::Node(0.5 * k + 0.25);
          case Prim::Double: return YAML::Node(1.0 / 3.0 + k);
          case Prim::String: return YAML::Node("s" + std::to_string(k));
        }
        return {};
      case Type::Kind::Struct: {
        const Struct* s = find(t.struct_name);
        if (!s) throw IdlError("type '" + t.struct_name + "' is not defined");
        return structure(*s, depth);
      }
      case Type::Kind::Sequence:
      case Type::Kind::Array: {
        YAML::Node seq(YAML::NodeType::Sequence);
        const std::size_t n = t.kind == Type::Kind::Array ? t.length : (t.length ? std::min(t.length, seq_len) : seq_len);
        for (std::size_t i = 0; i < n; ++i) seq.push_back(make(*t.element, depth + 1));
        return seq;
      }
    }
    return {};
  };
  return structure(*root, 0);
}

std::string to_yaml_text(const YAML::Node& node) {
  YAML::Emitter e;
  e.SetDoublePrecision(std::numeric_limits<double>::max_digits10 - 2);
  e << node;
  return e.c_str();
}

}  // namespace vlrr::idl

namespace vlrr::idl {

const std::vector<std::pair<const char*, const char*>>& embedded_idl_files();

const Schema& Schema::builtin() {
  static const Schema s = [] {
    Schema out;
    for (const auto& f : embedded_idl_files()) out.parse(f.second, std::string("idl/") + f.first);
    return out;
  }();
  return s;
}

}  // namespace vlrr::idl
