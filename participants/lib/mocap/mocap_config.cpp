#include "participants/lib/mocap/mocap_config.hpp"

#include "participants/lib/mocap/vicon.hpp"

#include <stdexcept>

namespace vlrr::mocap {

void MocapConfig::validate(const ConfigPath& at) const {
  if (is_vicon()) {
    if (body_name.empty()) at.child("body_name").fail("must name the Vicon object to track");
    if (body_name.size() > kViconNameSize)
      at.child("body_name").fail("Vicon object names are at most 24 bytes, got " + std::to_string(body_name.size()));
  }
  if (stream_rate_hz > 0 && 1.0 / stream_rate_hz >= estimator.max_dt_s)
    at.child("stream_rate_hz").fail("one frame (" + std::to_string(1.0 / stream_rate_hz) +
                                    " s) must be shorter than estimator.max_dt_s");
  estimator.validate(at.child("estimator"));
}

EulerConvention MocapConfig::euler() const {
  EulerConvention c = EulerConvention::kIntrinsicXYZ;
  if (!parse_euler_convention(euler_convention, c))
    throw std::invalid_argument("mocap: euler_convention must be intrinsic_xyz or extrinsic_xyz, got '" +
                                euler_convention + "'");
  return c;
}

}  // namespace vlrr::mocap
