// Result of parsing one motion-capture datagram: a value, or an error naming what was wrong.
//
// Parsers never throw and never read outside the span they are given. A bad packet is
// user input, not a broken invariant: it yields a ParseError with
//   - a reason code (for counters: HealthCounters::malformed_by_reason),
//   - the field that failed ("item[2].size") and its byte offset in the datagram,
//   - a message a user can act on ("item[2].size at offset 37: expected 72, got 80").
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <variant>

namespace vlrr::mocap {

enum class ParseReason : std::uint8_t {
  kTruncated = 0,       // the datagram ends inside a field
  kOversized,           // the datagram is longer than the format allows (Vicon: 1024 bytes)
  kBadMessageId,        // NatNet: not a frame of data (message id != 7)
  kBadLength,           // a length field disagrees with the datagram (NatNet byte count)
  kBadCount,            // a count is negative or cannot fit in the remaining bytes
  kBadItemSize,         // Vicon: item size != 72; NatNet 4.1: section byte count inconsistent
  kBadString,           // a NUL-terminated string runs off the end or is too long
  kUnsupportedVersion,  // NatNet version outside 3.0 .. 4.x
};
inline constexpr std::size_t kParseReasonCount = 8;

// Stable lower-case name for logs and status messages ("truncated", "bad_item_size", ...).
const char* to_string(ParseReason reason);

struct ParseError {
  ParseReason reason = ParseReason::kTruncated;
  std::string field;        // dotted path of the field that failed, e.g. "rigid_bodies[1].flags"
  std::size_t offset = 0;   // [bytes] from the start of the datagram
  std::string message;      // "<field> at offset <n>: <what>"
};

// Builds a ParseError with the message "<field> at offset <offset>: <what>".
ParseError make_parse_error(ParseReason reason, std::string field, std::size_t offset, const std::string& what);

// Either a parsed value or a ParseError. Check ok() before value().
template <class T>
class ParseResult {
 public:
  ParseResult(T value) : v_(std::move(value)) {}            // NOLINT: implicit on purpose
  ParseResult(ParseError error) : v_(std::move(error)) {}   // NOLINT: implicit on purpose

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  const T& value() const { return std::get<0>(v_); }
  T& value() { return std::get<0>(v_); }
  const ParseError& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, ParseError> v_;
};

}  // namespace vlrr::mocap
