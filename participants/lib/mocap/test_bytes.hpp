// Test helper: writes wire fields little-endian, one by one, so tests can lay out packets by
// hand from the documented formats (independently of the library's encoders).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace vlrr::mocap::test {

class Bytes {
 public:
  Bytes& u8(std::uint32_t v) { b_.push_back(static_cast<std::uint8_t>(v)); return *this; }
  Bytes& u16(std::uint32_t v) { return le(v, 2); }
  Bytes& i16(std::int32_t v) { return le(static_cast<std::uint16_t>(v), 2); }
  Bytes& u32(std::uint32_t v) { return le(v, 4); }
  Bytes& i32(std::int32_t v) { return le(static_cast<std::uint32_t>(v), 4); }
  Bytes& u64(std::uint64_t v) { return le(v, 8); }
  Bytes& f32(float v) { std::uint32_t x; std::memcpy(&x, &v, 4); return le(x, 4); }
  Bytes& f64(double v) { std::uint64_t x; std::memcpy(&x, &v, 8); return le(x, 8); }
  Bytes& chars(const std::string& s, std::size_t n) {  // fixed field, NUL-padded
    for (std::size_t i = 0; i < n; ++i) b_.push_back(i < s.size() ? static_cast<std::uint8_t>(s[i]) : 0);
    return *this;
  }
  Bytes& cstr(const std::string& s) { chars(s, s.size()); return u8(0); }
  Bytes& raw(const std::vector<std::uint8_t>& v) { b_.insert(b_.end(), v.begin(), v.end()); return *this; }
  std::size_t size() const { return b_.size(); }
  void set_u16(std::size_t at, std::uint32_t v) { b_[at] = static_cast<std::uint8_t>(v); b_[at + 1] = static_cast<std::uint8_t>(v >> 8); }
  void set_u32(std::size_t at, std::uint32_t v) { for (int i = 0; i < 4; ++i) b_[at + i] = static_cast<std::uint8_t>(v >> (8 * i)); }
  const std::vector<std::uint8_t>& vec() const { return b_; }

 private:
  Bytes& le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    return *this;
  }
  std::vector<std::uint8_t> b_;
};

}  // namespace vlrr::mocap::test
