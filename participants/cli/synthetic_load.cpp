#include "participants/cli/synthetic_load.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <thread>

#include "participants/lib/base/idl_schema.hpp"

namespace vlrr::cli {

double nearest_rank_quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double last = static_cast<double>(v.size() - 1);
  return v[static_cast<std::size_t>(std::min(last, q * last + 0.5))];
}

std::vector<topics::TopicSpec> registry_load() {
  std::vector<topics::TopicSpec> load;
  for (const auto& t : topics::all())
    if (t.rate_hz > 0) load.push_back(t);
  return load;
}

SyntheticLoad::SyntheticLoad(dds::Participant& p, const std::vector<topics::TopicSpec>& load, std::size_t seq_len) {
  const idl::Schema& schema = idl::Schema::builtin();
  for (const auto& t : load) {
    const std::string type = topics::dds_type_name(t.ros_type);
    Stream s;
    s.spec = t;
    s.writer = &p.raw_writer(t);
    s.sample.bytes = schema.encode(type, schema.example(type, 1, seq_len));
    streams_.push_back(std::move(s));
  }
}

void SyntheticLoad::wait_for_matched(std::size_t readers, double timeout_s, const char* reader_name) const {
  for (const auto& s : streams_)
    if (!s.writer->wait_for_matched(readers, timeout_s))
      throw std::runtime_error(std::string(reader_name) + " did not subscribe to " + s.spec.ros_name);
}

void SyntheticLoad::run(double duration_s, Shutdown& sd, const std::function<void(Stream&)>& before_write) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const auto end = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(duration_s));
  if (streams_.empty()) return;
  std::vector<uint64_t> base;  // what each stream had sent before this run
  for (const auto& s : streams_) base.push_back(s.sent);
  auto due = [&](const Stream& s) {
    const auto i = static_cast<std::size_t>(&s - streams_.data());
    return t0 + std::chrono::duration_cast<Clock::duration>(
                    std::chrono::duration<double>(static_cast<double>(s.sent - base[i]) / s.spec.rate_hz));
  };
  while (!sd.requested()) {
    auto next = std::min_element(streams_.begin(), streams_.end(),
                                 [&](const Stream& x, const Stream& y) { return due(x) < due(y); });
    const auto when = due(*next);
    if (when >= end) break;
    std::this_thread::sleep_until(when);
    if (before_write) before_write(*next);
    next->writer->write(next->sample);
    ++next->sent;
  }
}

}  // namespace vlrr::cli
