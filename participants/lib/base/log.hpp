// Logging: spdlog with the process name, and a rate limiter so a warning in a 100 Hz
// loop prints at most once per period with the count of what it held back.
#pragma once

#include <spdlog/spdlog.h>

#include <cstdint>
#include <mutex>
#include <string>

namespace vlrr {

// Sets the default logger's pattern ("[time] [name] [level] msg") and level
// ("trace", "debug", "info", "warn", "error", "off"); logs go to stderr.
void init_logging(const std::string& process_name, const std::string& level = "info");

class RateLimiter {
 public:
  explicit RateLimiter(double period_s = 1.0) : period_ns_(static_cast<int64_t>(period_s * 1e9)) {}
  // True when a message may print now; `suppressed` gets how many were held back since.
  bool allow(int64_t now_ns, uint64_t* suppressed = nullptr);

 private:
  int64_t period_ns_;
  int64_t last_ns_ = INT64_MIN;
  uint64_t held_ = 0;
  std::mutex mutex_;
};

}  // namespace vlrr
