// Little-endian reading and writing of wire fields (internal to the mocap parsers).
//
// ByteReader never reads past the span it was given: every read checks the remaining
// length first and, when short, records a kTruncated error naming the field and offset
// and returns false. Values are assembled byte by byte, so the host's endianness and
// the span's alignment do not matter.
#pragma once

#include "participants/lib/mocap/parse_result.hpp"

#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

namespace vlrr::mocap::detail {

class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(data ? size : 0) {}

  std::size_t offset() const { return off_; }
  std::size_t remaining() const { return size_ - off_; }
  std::size_t size() const { return size_; }

  // Where the next fields live, for error messages only: up to two levels of
  // "name[index]" (e.g. skeletons[1].rigid_bodies[3]). Cheap: nothing is formatted
  // unless a read fails. Pass index < 0 for a plain name.
  void enter(int level, const char* name, long index) {
    if (level < 0 || level > 1) return;
    ctx_[level] = {name, index};
    if (level == 0) ctx_[1] = {nullptr, -1};
  }
  void leave(int level) {
    if (level < 0 || level > 1) return;
    ctx_[level] = {nullptr, -1};
    if (level == 0) ctx_[1] = {nullptr, -1};
  }

  // The first error recorded (reads after a failure keep failing and keep the first error).
  const std::optional<ParseError>& error() const { return error_; }
  bool failed() const { return error_.has_value(); }
  void fail(ParseReason reason, const char* field, std::size_t at, const std::string& what) {
    if (error_) return;
    std::string path;
    for (const auto& c : ctx_) {
      if (!c.name) continue;
      path += c.name;
      if (c.index >= 0) path += "[" + std::to_string(c.index) + "]";
      path += ".";
    }
    path += field;
    error_ = make_parse_error(reason, path, at, what);
  }

  bool need(std::size_t n, const char* field) {
    if (failed()) return false;
    if (n > remaining()) {
      fail(ParseReason::kTruncated, field, off_,
           "need " + std::to_string(n) + " bytes, datagram has " + std::to_string(remaining()) + " left");
      return false;
    }
    return true;
  }

  bool skip(std::size_t n, const char* field) {
    if (!need(n, field)) return false;
    off_ += n;
    return true;
  }

  bool u8(std::uint8_t& out, const char* field) {
    if (!need(1, field)) return false;
    out = data_[off_++];
    return true;
  }
  bool u16(std::uint16_t& out, const char* field) {
    std::uint64_t v = 0;
    if (!le(2, v, field)) return false;
    out = static_cast<std::uint16_t>(v);
    return true;
  }
  bool i16(std::int16_t& out, const char* field) {
    std::uint16_t v = 0;
    if (!u16(v, field)) return false;
    out = static_cast<std::int16_t>(v);
    return true;
  }
  bool u32(std::uint32_t& out, const char* field) {
    std::uint64_t v = 0;
    if (!le(4, v, field)) return false;
    out = static_cast<std::uint32_t>(v);
    return true;
  }
  bool i32(std::int32_t& out, const char* field) {
    std::uint32_t v = 0;
    if (!u32(v, field)) return false;
    out = static_cast<std::int32_t>(v);
    return true;
  }
  bool u64(std::uint64_t& out, const char* field) { return le(8, out, field); }
  bool f32(float& out, const char* field) {
    std::uint32_t bits = 0;
    if (!u32(bits, field)) return false;
    std::memcpy(&out, &bits, sizeof out);
    return true;
  }
  bool f64(double& out, const char* field) {
    std::uint64_t bits = 0;
    if (!u64(bits, field)) return false;
    std::memcpy(&out, &bits, sizeof out);
    return true;
  }
  // Copies n raw bytes (for fixed-size name fields).
  bool bytes(std::size_t n, std::string& out, const char* field) {
    if (!need(n, field)) return false;
    out.assign(reinterpret_cast<const char*>(data_ + off_), n);
    off_ += n;
    return true;
  }
  // A NUL-terminated string of at most max_len characters (the NUL not counted).
  bool cstring(std::size_t max_len, std::string& out, const char* field) {
    if (failed()) return false;
    const std::size_t start = off_;
    const std::size_t limit = remaining() < max_len + 1 ? remaining() : max_len + 1;
    const void* nul = limit ? std::memchr(data_ + off_, 0, limit) : nullptr;
    if (!nul) {
      fail(remaining() <= max_len ? ParseReason::kTruncated : ParseReason::kBadString, field, start,
           remaining() <= max_len ? "string has no terminating NUL before the end of the datagram"
                                  : "string longer than " + std::to_string(max_len) + " characters");
      return false;
    }
    const std::size_t len = static_cast<std::size_t>(static_cast<const std::uint8_t*>(nul) - (data_ + off_));
    out.assign(reinterpret_cast<const char*>(data_ + off_), len);
    off_ += len + 1;
    return true;
  }

 private:
  bool le(std::size_t n, std::uint64_t& out, const char* field) {
    if (!need(n, field)) return false;
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(data_[off_ + i]) << (8 * i);
    off_ += n;
    out = v;
    return true;
  }

  struct Context {
    const char* name;
    long index;
  };
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t off_ = 0;
  Context ctx_[2] = {{nullptr, -1}, {nullptr, -1}};
  std::optional<ParseError> error_;
};

class ByteWriter {
 public:
  std::vector<std::uint8_t>& buffer() { return buf_; }
  std::size_t size() const { return buf_.size(); }

  void u8(std::uint8_t v) { buf_.push_back(v); }
  void u16(std::uint16_t v) { le(v, 2); }
  void i16(std::int16_t v) { le(static_cast<std::uint16_t>(v), 2); }
  void u32(std::uint32_t v) { le(v, 4); }
  void i32(std::int32_t v) { le(static_cast<std::uint32_t>(v), 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  void f32(float v) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    le(bits, 4);
  }
  void f64(double v) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    le(bits, 8);
  }
  // Exactly n bytes: s truncated or NUL-padded.
  void fixed_string(const std::string& s, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) buf_.push_back(i < s.size() ? static_cast<std::uint8_t>(s[i]) : 0);
  }
  void cstring(const std::string& s) {
    for (char c : s) buf_.push_back(static_cast<std::uint8_t>(c));
    buf_.push_back(0);
  }
  // Overwrites a 16/32-bit field written earlier (for length fields known only at the end).
  void patch_u16(std::size_t at, std::uint16_t v) {
    for (std::size_t i = 0; i < 2; ++i) buf_[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  void patch_u32(std::size_t at, std::uint32_t v) {
    for (std::size_t i = 0; i < 4; ++i) buf_[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  }

 private:
  void le(std::uint64_t v, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) buf_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  std::vector<std::uint8_t> buf_;
};

}  // namespace vlrr::mocap::detail
