// libFuzzer target for parse_vicon (built by run_fuzz.sh with -fsanitize=fuzzer,address,undefined).
// Beyond "no crash": a datagram that parses must re-encode to a datagram that parses to the
// same items, and every seen pose must survive encode_vicon -> parse -> to_body_pose.
#include "participants/lib/mocap/vicon.hpp"

#include <cmath>
#include <cstring>

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void check(bool ok) {
  if (!ok) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vlrr::mocap;
  const auto r = parse_vicon(data, size);
  if (!r.ok()) {
    check(!r.error().message.empty() && r.error().offset <= size + kViconMaxDatagram);
    return 0;
  }
  const ViconFrame& f = r.value();
  check(f.items.size() <= kViconMaxItems);

  // raw round trip: bit-exact
  const auto again = encode_vicon_frame(f);
  const auto r2 = parse_vicon(again.data(), again.size());
  check(r2.ok() && r2.value().frame_number == f.frame_number && r2.value().items.size() == f.items.size());
  for (std::size_t i = 0; i < f.items.size(); ++i) {
    const ViconItem& a = f.items[i];
    const ViconItem& b = r2.value().items[i];
    check(a.name == b.name && a.item_id == b.item_id);
    for (int k = 0; k < 3; ++k)
      check(same_bits(a.translation_mm[k], b.translation_mm[k]) && same_bits(a.rotation_rad[k], b.rotation_rad[k]));
  }

  // world-frame round trip, both Euler conventions
  for (EulerConvention c : {EulerConvention::kIntrinsicXYZ, EulerConvention::kExtrinsicXYZ}) {
    std::vector<BodyPose> poses;
    for (const auto& item : f.items) poses.push_back(to_body_pose(item, c));
    for (const auto& p : poses)
      if (p.seen) check(std::abs(p.q_WB.norm() - 1.0) < 1e-9 && p.q_WB.w() >= 0);
    const auto bytes = encode_vicon(f.frame_number, poses, c);
    const auto r3 = parse_vicon(bytes.data(), bytes.size());
    check(r3.ok() && r3.value().items.size() == poses.size());
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const BodyPose back = to_body_pose(r3.value().items[i], c);
      if (!poses[i].seen) continue;  // written as zeros
      // a seen pose may come back occluded only if it rounds to all-zero (tiny values)
      if (!back.seen) {
        check(poses[i].p_W.norm() < 1e-300 || !std::isfinite(poses[i].p_W.norm() * 1000.0));
        continue;
      }
      const double scale = std::max(1.0, poses[i].p_W.norm());
      if (std::isfinite(poses[i].p_W.norm() * 1000.0)) check((back.p_W - poses[i].p_W).norm() <= 1e-12 * scale);
      check(back.q_WB.angularDistance(poses[i].q_WB) < 1e-6);
    }
  }
  return 0;
}
