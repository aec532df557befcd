// Velocity and body rates of one rigid body from its successive motion-capture poses.
//
// Inputs:  update(t_s, p_W, q_WB): sample time [s] on a monotonic time base (the ingest
//          derives it from frame numbers and the stream rate when known, so a missing frame
//          gives dt = 2 / rate; else from the NatNet timestamp or the receive time), the
//          measured position [m] world frame and attitude body -> world.
// Outputs: output(): the measured pose as given, q_WB sign-continuous (q and -q are the same
//          attitude; the estimator flips each sample into the previous one's hemisphere and
//          publishes w >= 0), v_W [m/s] world frame, w_B [rad/s] body frame, twist_valid.
// Filters (EstimatorConfig::filter):
//   "none"        finite differences of the last two samples.
//   "lowpass"     finite differences through a first-order low-pass whose gain follows dt,
//                 a = 1 - exp(-2 pi f_c dt), so a gap or jitter changes the gain, not the cutoff.
//   "alpha_beta"  alpha-beta tracker: on R^3 for position, and on SO(3) for attitude (predict
//                 q * exp(w dt), residual log(q_pred^-1 q_meas) in the body frame). Converges to
//                 the exact velocity of a constant-velocity / constant-rate motion.
// All filters start from the two-point difference at the second sample (no ramp from zero).
// Invariants: dt <= min_dt_s (a repeated time stamp) updates the pose but not the twist;
// dt > max_dt_s, dt < 0 or a non-finite input restarts the filter (twist_valid = false until
// the next sample), so a long dropout never turns into a velocity spike.
#pragma once

#include "participants/lib/base/config.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <string>

namespace vlrr::mocap {

struct EstimatorConfig {
  std::string filter = "alpha_beta";  // none | lowpass | alpha_beta
  double lowpass_cutoff_hz = 15.0;    // [Hz] lowpass cutoff
  double alpha = 0.6;                 // alpha_beta position/attitude gain, (0, 1]
  double beta = 0.15;                 // alpha_beta velocity/rate gain, (0, 4 - 2 alpha)
  double min_dt_s = 1e-4;             // [s] below this, samples are simultaneous
  double max_dt_s = 0.25;             // [s] above this, the filter restarts

  template <class V>
  void visit(V& v) {
    v("filter", filter, one_of({"none", "lowpass", "alpha_beta"}));
    v("lowpass_cutoff_hz", lowpass_cutoff_hz, greater_than(0.0));
    v("alpha", alpha, in_range(1e-6, 1.0));
    v("beta", beta, greater_than(0.0));
    v("min_dt_s", min_dt_s, greater_than(0.0));
    v("max_dt_s", max_dt_s, greater_than(0.0));
  }
  void validate(const ConfigPath& at) const;
};

struct BodyState {
  double t_s = 0;                                           // [s] estimator time base
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();            // [m] world frame, measured
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity(); // body -> world, measured, w >= 0
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();            // [m/s] world frame; zero if !twist_valid
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();            // [rad/s] body frame; zero if !twist_valid
  bool twist_valid = false;
};

class StateEstimator {
 public:
  explicit StateEstimator(EstimatorConfig config = {});

  // Feeds one pose. Returns true when output() holds a pose (false only for non-finite input).
  bool update(double t_s, const Eigen::Vector3d& p_W, const Eigen::Quaterniond& q_WB);
  const BodyState& output() const { return out_; }
  // Forgets the history (after a resync or a stale stream).
  void reset();
  std::uint64_t restarts() const { return restarts_; }

 private:
  enum class Kind { kNone, kLowpass, kAlphaBeta };
  EstimatorConfig cfg_;
  Kind kind_ = Kind::kAlphaBeta;
  int samples_ = 0;  // since the last reset
  double t_prev_ = 0;
  Eigen::Vector3d p_prev_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_prev_ = Eigen::Quaterniond::Identity();  // sign-continuous measurement
  // alpha_beta state
  Eigen::Vector3d p_est_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_est_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_est_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_est_ = Eigen::Vector3d::Zero();
  std::uint64_t restarts_ = 0;
  BodyState out_;
};

// Rotation vector [rad] of a unit quaternion (axis * angle, angle in [0, pi]); sign-safe.
Eigen::Vector3d quaternion_log(const Eigen::Quaterniond& q);
// Unit quaternion of a rotation vector [rad].
Eigen::Quaterniond quaternion_exp(const Eigen::Vector3d& r);

}  // namespace vlrr::mocap
