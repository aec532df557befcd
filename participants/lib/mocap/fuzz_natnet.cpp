// libFuzzer target for parse_natnet, every supported version per input (built by run_fuzz.sh).
// Beyond "no crash": a frame that parses must re-encode to bytes that parse to the same rigid
// bodies and trailer, and its poses must convert to unit quaternions.
#include "participants/lib/mocap/natnet.hpp"

#include <cmath>
#include <cstring>

namespace {

void check(bool ok) {
  if (!ok) __builtin_trap();
}

template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vlrr::mocap;
  static const NatNetVersion kVersions[] = {{3, 0}, {3, 1}, {4, 0}, {4, 1}, {4, 2}, {2, 9}, {5, 0}};
  for (const NatNetVersion& v : kVersions) {
    const auto r = parse_natnet(data, size, v);
    if (!r.ok()) {
      check(!r.error().message.empty());
      continue;
    }
    check(v.supported());
    const NatNetFrame& f = r.value();
    check(f.rigid_bodies.size() * kNatNetRigidBodySize <= size);
    for (const auto& b : f.rigid_bodies) {
      const BodyPose p = to_body_pose(b);
      if (p.seen) check(std::abs(p.q_WB.norm() - 1.0) < 1e-9 && p.p_W.allFinite());
    }
    NatNetTestExtras x;
    x.trailer = f.trailer.has_value();
    x.end_tag = f.trailer && f.trailer->has_end_tag;
    const auto bytes = encode_natnet(f, v, x);
    const auto r2 = parse_natnet(bytes.data(), bytes.size(), v);
    check(r2.ok() && r2.value().frame_number == f.frame_number &&
          r2.value().rigid_bodies.size() == f.rigid_bodies.size() &&
          r2.value().trailer.has_value() == f.trailer.has_value());
    for (std::size_t i = 0; i < f.rigid_bodies.size(); ++i) {
      const auto& a = f.rigid_bodies[i];
      const auto& b = r2.value().rigid_bodies[i];
      check(a.id == b.id && a.flags == b.flags && same_bits(a.position_m, b.position_m) &&
            same_bits(a.quaternion_xyzw, b.quaternion_xyzw) && same_bits(a.mean_error_m, b.mean_error_m));
    }
    if (f.trailer) {
      const auto& a = *f.trailer;
      const auto& b = *r2.value().trailer;
      check(same_bits(a.timestamp_s, b.timestamp_s) && a.transmit_ticks == b.transmit_ticks &&
            a.precision_timestamp_s == b.precision_timestamp_s && a.flags == b.flags &&
            a.has_end_tag == b.has_end_tag);
    }
  }
  return 0;
}
