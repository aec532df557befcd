// Parameters of the motion-capture ingest core (the YAML section the node loads, e.g. "mocap").
//
//   source: vicon            # vicon | natnet
//   body_name: vlrr_quad     # Vicon object name (<= 24 bytes)
//   body_id: 1               # NatNet rigid-body streaming id
//   natnet_major: 4          # NatNet version the server streams (3.0 .. 4.x)
//   natnet_minor: 1
//   stream_rate_hz: 0        # 0 = unknown: time from the NatNet timestamp, else the rate measured from frame numbers
//   euler_convention: intrinsic_xyz   # Vicon Euler XYZ reading, see pose.hpp
//   latency_s: 0.0           # stamp = receive time - latency_s
//   estimator: {filter: alpha_beta, alpha: 0.6, beta: 0.15, ...}   # estimator.hpp
//   health: {stale_timeout_s: 0.1, resync_after_frames: 20}        # health.hpp
#pragma once

#include "participants/lib/base/config.hpp"
#include "participants/lib/mocap/estimator.hpp"
#include "participants/lib/mocap/health.hpp"
#include "participants/lib/mocap/natnet.hpp"
#include "participants/lib/mocap/pose.hpp"

#include <string>

namespace vlrr::mocap {

struct MocapConfig {
  std::string source = "vicon";               // vicon | natnet
  std::string body_name = "vlrr_quad";        // Vicon: object name
  int body_id = 1;                            // NatNet: rigid body streaming id
  int natnet_major = 4;                       // NatNet bitstream version
  int natnet_minor = 1;
  double stream_rate_hz = 0.0;                // [Hz] frame rate of the source; 0 = unknown
  std::string euler_convention = "intrinsic_xyz";  // intrinsic_xyz | extrinsic_xyz
  double latency_s = 0.0;                     // [s] capture-to-receive latency subtracted from the stamp
  EstimatorConfig estimator;
  HealthConfig health;

  template <class V>
  void visit(V& v) {
    v("source", source, one_of({"vicon", "natnet"}));
    v("body_name", body_name);
    v("body_id", body_id);
    v("natnet_major", natnet_major, in_range(3, 4));
    v("natnet_minor", natnet_minor, in_range(0, 99));
    v("stream_rate_hz", stream_rate_hz, in_range(0.0, 100000.0));
    v("euler_convention", euler_convention, one_of({"intrinsic_xyz", "extrinsic_xyz"}));
    v("latency_s", latency_s, in_range(0.0, 10.0));
    v("estimator", estimator);
    v("health", health);
  }
  void validate(const ConfigPath& at) const;

  bool is_vicon() const { return source == "vicon"; }
  NatNetVersion natnet_version() const { return {natnet_major, natnet_minor}; }
  EulerConvention euler() const;
};

}  // namespace vlrr::mocap
