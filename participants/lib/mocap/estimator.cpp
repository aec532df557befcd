#include "participants/lib/mocap/estimator.hpp"

#include <cmath>

namespace vlrr::mocap {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

void EstimatorConfig::validate(const ConfigPath& at) const {
  if (beta >= 4.0 - 2.0 * alpha)
    at.child("beta").fail("must be < 4 - 2 * alpha = " + std::to_string(4.0 - 2.0 * alpha) +
                          " for a stable alpha-beta filter, got " + std::to_string(beta));
  if (min_dt_s >= max_dt_s) at.child("min_dt_s").fail("must be < max_dt_s");
}

Eigen::Vector3d quaternion_log(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();  // small angle: log ~ 2 * vec
  const double angle = 2.0 * std::atan2(s, q.w());
  return q.vec() * (angle / s);
}

Eigen::Quaterniond quaternion_exp(const Eigen::Vector3d& r) {
  const double angle = r.norm();
  if (angle < 1e-12) {
    Eigen::Quaterniond q(1.0, 0.5 * r.x(), 0.5 * r.y(), 0.5 * r.z());
    return q.normalized();
  }
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, r / angle));
}

StateEstimator::StateEstimator(EstimatorConfig config) : cfg_(std::move(config)) {
  if (cfg_.filter == "none") kind_ = Kind::kNone;
  else if (cfg_.filter == "lowpass") kind_ = Kind::kLowpass;
  else kind_ = Kind::kAlphaBeta;
}

void StateEstimator::reset() {
  samples_ = 0;
  out_.twist_valid = false;
  out_.v_W.setZero();
  out_.w_B.setZero();
}

bool StateEstimator::update(double t_s, const Eigen::Vector3d& p_W, const Eigen::Quaterniond& q_in) {
  if (!std::isfinite(t_s) || !p_W.allFinite() || !q_in.coeffs().allFinite() || q_in.norm() < 1e-9) {
    reset();
    return false;
  }
  Eigen::Quaterniond q = q_in.normalized();
  if (samples_ > 0) {
    const double dt = t_s - t_prev_;
    if (dt < 0 || dt > cfg_.max_dt_s) {
      ++restarts_;
      reset();
    } else if (dt <= cfg_.min_dt_s) {
      // Same instant: keep the twist, take the newer pose.
      if (q.dot(q_prev_) < 0) q.coeffs() = -q.coeffs();
      p_prev_ = p_W;
      q_prev_ = q;
      out_.p_W = p_W;
      out_.q_WB = q.w() < 0 ? Eigen::Quaterniond(-q.coeffs()) : q;
      return true;
    }
  }
  // Hemisphere continuity: q and -q are one attitude; keep successive samples close.
  if (samples_ > 0 && q.dot(q_prev_) < 0) q.coeffs() = -q.coeffs();

  if (samples_ == 0) {
    p_est_ = p_W;
    q_est_ = q;
    v_est_.setZero();
    w_est_.setZero();
    out_.twist_valid = false;
  } else {
    const double dt = t_s - t_prev_;
    const Eigen::Vector3d v_raw = (p_W - p_prev_) / dt;
    const Eigen::Vector3d w_raw = quaternion_log(q_prev_.conjugate() * q) / dt;  // body frame
    if (samples_ == 1 || kind_ == Kind::kNone) {
      v_est_ = v_raw;
      w_est_ = w_raw;
      p_est_ = p_W;
      q_est_ = q;
    } else if (kind_ == Kind::kLowpass) {
      const double a = 1.0 - std::exp(-2.0 * kPi * cfg_.lowpass_cutoff_hz * dt);
      v_est_ += a * (v_raw - v_est_);
      w_est_ += a * (w_raw - w_est_);
      p_est_ = p_W;
      q_est_ = q;
    } else {  // alpha-beta on R^3 and SO(3)
      const Eigen::Vector3d p_pred = p_est_ + v_est_ * dt;
      const Eigen::Vector3d rp = p_W - p_pred;
      p_est_ = p_pred + cfg_.alpha * rp;
      v_est_ += (cfg_.beta / dt) * rp;
      const Eigen::Quaterniond q_pred = (q_est_ * quaternion_exp(w_est_ * dt)).normalized();
      const Eigen::Vector3d rq = quaternion_log(q_pred.conjugate() * q);
      q_est_ = (q_pred * quaternion_exp(cfg_.alpha * rq)).normalized();
      w_est_ += (cfg_.beta / dt) * rq;
    }
    out_.twist_valid = true;
  }
  ++samples_;
  t_prev_ = t_s;
  p_prev_ = p_W;
  q_prev_ = q;
  out_.t_s = t_s;
  out_.p_W = p_W;
  out_.q_WB = q.w() < 0 ? Eigen::Quaterniond(-q.coeffs()) : q;
  out_.v_W = out_.twist_valid ? v_est_ : Eigen::Vector3d::Zero();
  out_.w_B = out_.twist_valid ? w_est_ : Eigen::Vector3d::Zero();
  return true;
}

}  // namespace vlrr::mocap
