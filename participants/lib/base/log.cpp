#include "participants/lib/base/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

namespace vlrr {

void init_logging(const std::string& process_name, const std::string& level) {
  auto logger = spdlog::stderr_color_mt(process_name);
  logger->set_pattern("[%H:%M:%S.%e] [%n] [%^%l%$] %v");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(level));
}

bool RateLimiter::allow(int64_t now_ns, uint64_t* suppressed) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (last_ns_ != INT64_MIN && now_ns - last_ns_ < period_ns_) {
    ++held_;
    return false;
  }
  if (suppressed) *suppressed = held_;
  held_ = 0;
  last_ns_ = now_ns;
  return true;
}

}  // namespace vlrr
