// Benchmark support. A synthetic load for the benchmarks (vlrr bag bench, vlrr bench foxglove): one raw writer
// per topic with an example payload of its type (idl/), written at each topic's rate on an
// exact schedule.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "participants/lib/base/shutdown.hpp"
#include "participants/lib/base/topics.hpp"
#include "participants/lib/dds/dds.hpp"
#include "participants/lib/dds/raw_type.hpp"

namespace vlrr::cli {

// The q-quantile of v by the nearest rank, round(q (n - 1)); 0 for an empty v.
double nearest_rank_quantile(std::vector<double> v, double q);

// The registry topics that have a rate, at that rate.
std::vector<topics::TopicSpec> registry_load();

class SyntheticLoad {
 public:
  struct Stream {
    topics::TopicSpec spec;
    dds::Writer<dds::RawSample>* writer = nullptr;
    dds::RawSample sample;
    uint64_t sent = 0;
  };
  // seq_len: elements per sequence in the example payloads.
  SyntheticLoad(dds::Participant& p, const std::vector<topics::TopicSpec>& load, std::size_t seq_len);
  // Until every writer has `readers` readers; throws naming the first topic without.
  void wait_for_matched(std::size_t readers, double timeout_s, const char* reader_name) const;
  // Writes on schedule for duration_s (or until shutdown); `before_write` may edit a payload
  // just before it goes (a send stamp).
  void run(double duration_s, Shutdown& sd, const std::function<void(Stream&)>& before_write = {});
  std::vector<Stream>& streams() { return streams_; }

 private:
  std::vector<Stream> streams_;
};

}  // namespace vlrr::cli
