// The core of `vlrr bag play`, without DDS and with the clock injected: which messages go
// out and when. A message stamped t goes out (t - t0) / rate after playback began, t0
// being the first message played (the bag's start plus start_offset); each loop repeats
// the bag after the previous one ended. The caller's wait_until() sleeps (or, in tests,
// records) and returns false to stop early.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "participants/lib/bag/reader.hpp"

namespace vlrr::bag {

struct PlayOptions {
  double rate = 1.0;                // playback speed factor, > 0
  bool loop = false;                // start over at the end, until stopped
  std::vector<std::string> topics;  // ROS names to play; empty: all
  double start_offset_s = 0.0;      // [s] skip this much of the bag's start, >= 0
};

struct PlayStats {
  uint64_t published = 0;
  uint64_t loops = 0;  // complete passes through the bag
};

// Throws std::invalid_argument on a bad option, std::runtime_error on a bad bag or topic.
// wait_until(offset_ns): block until offset_ns after playback began; false stops playback.
PlayStats play(Reader& reader, const PlayOptions& options,
               const std::function<void(const TopicInfo&, const BagMessage&)>& publish,
               const std::function<bool(int64_t offset_ns)>& wait_until);

}  // namespace vlrr::bag
