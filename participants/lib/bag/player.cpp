#include "participants/lib/bag/player.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace vlrr::bag {

PlayStats play(Reader& reader, const PlayOptions& options,
               const std::function<void(const TopicInfo&, const BagMessage&)>& publish,
               const std::function<bool(int64_t offset_ns)>& wait_until) {
  if (!(options.rate > 0.0) || !std::isfinite(options.rate))
    throw std::invalid_argument("--rate: must be a positive number, got " + std::to_string(options.rate));
  if (!(options.start_offset_s >= 0.0) || !std::isfinite(options.start_offset_s))
    throw std::invalid_argument("--start-offset: must be 0 or more seconds, got " +
                                std::to_string(options.start_offset_s));
  const int64_t bag_start = reader.metadata().starting_time_ns;
  int64_t start_ns = std::numeric_limits<int64_t>::min();
  if (options.start_offset_s > 0.0 && bag_start != kNoStartingTime)
    start_ns = bag_start + static_cast<int64_t>(std::llround(options.start_offset_s * 1e9));

  PlayStats stats;
  int64_t base_ns = 0;  // offset at which this pass began
  BagMessage m;
  for (;;) {
    reader.open(options.topics, start_ns);
    bool first = true;
    int64_t t0 = 0, last_offset = 0;
    uint64_t in_pass = 0;
    while (reader.next(m)) {
      if (first) {
        t0 = m.timestamp_ns;
        first = false;
      }
      const double since_ns = static_cast<double>(m.timestamp_ns - t0) / options.rate;
      last_offset = base_ns + static_cast<int64_t>(std::llround(since_ns));
      if (!wait_until(last_offset)) return stats;
      publish(reader.topics()[m.topic], m);
      ++stats.published;
      ++in_pass;
    }
    ++stats.loops;
    if (!options.loop || in_pass == 0) return stats;
    base_ns = last_offset;
  }
}

}  // namespace vlrr::bag
