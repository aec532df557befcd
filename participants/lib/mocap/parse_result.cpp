#include "participants/lib/mocap/parse_result.hpp"

namespace vlrr::mocap {

const char* to_string(ParseReason reason) {
  switch (reason) {
    case ParseReason::kTruncated: return "truncated";
    case ParseReason::kOversized: return "oversized";
    case ParseReason::kBadMessageId: return "bad_message_id";
    case ParseReason::kBadLength: return "bad_length";
    case ParseReason::kBadCount: return "bad_count";
    case ParseReason::kBadItemSize: return "bad_item_size";
    case ParseReason::kBadString: return "bad_string";
    case ParseReason::kUnsupportedVersion: return "unsupported_version";
  }
  return "unknown";
}

ParseError make_parse_error(ParseReason reason, std::string field, std::size_t offset, const std::string& what) {
  ParseError e;
  e.reason = reason;
  e.message = field + " at offset " + std::to_string(offset) + ": " + what;
  e.field = std::move(field);
  e.offset = offset;
  return e;
}

}  // namespace vlrr::mocap
