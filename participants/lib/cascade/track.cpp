#include "participants/lib/cascade/track.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>


namespace vlrr::autopilot {

TrackPlan::TrackPlan(std::vector<TrackPoint> points) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    const TrackPoint& q = points[i];
    const bool finite = std::isfinite(q.t_s) && q.p_W.allFinite() && q.v_W.allFinite() && q.a_W.allFinite() &&
                        std::isfinite(q.yaw_rad) && q.w_B.allFinite();
    if (!finite || (i > 0 && !(q.t_s > points[i - 1].t_s))) return;
  }
  pts_ = std::move(points);
}

TrackPoint TrackPlan::at(double t) const {
  if (pts_.empty()) return {};
  if (!(t > pts_.front().t_s)) return pts_.front();
  if (t >= pts_.back().t_s) {
    TrackPoint e = pts_.back();
    e.t_s = t;
    e.v_W.setZero();
    e.a_W.setZero();
    e.w_B.setZero();
    e.u_N.setConstant(std::numeric_limits<double>::quiet_NaN());
    return e;
  }
  const auto it = std::upper_bound(pts_.begin(), pts_.end(), t, [](double s, const TrackPoint& q) { return s < q.t_s; });
  const TrackPoint& b = *it;
  const TrackPoint& a = *(it - 1);
  const double s = (t - a.t_s) / (b.t_s - a.t_s);
  TrackPoint o;
  o.t_s = t;
  o.p_W = a.p_W + s * (b.p_W - a.p_W);
  o.v_W = a.v_W + s * (b.v_W - a.v_W);
  o.a_W = a.a_W + s * (b.a_W - a.a_W);
  o.w_B = a.w_B + s * (b.w_B - a.w_B);
  Eigen::Vector4d qb = b.q_WB;
  if (qb.dot(a.q_WB) < 0) qb = -qb;
  o.q_WB = (a.q_WB + s * (qb - a.q_WB)).normalized();
  o.u_N = a.u_N;  // held between points, as the plan holds its inputs
  const double dyaw = std::remainder(b.yaw_rad - a.yaw_rad, 2.0 * M_PI);
  o.yaw_rad = a.yaw_rad + s * dyaw;
  return o;
}

double TrackPlan::nearest_s(const Eigen::Vector3d& p, const Eigen::Vector3d& v, double from_s, double to_s,
                            double w) const {
  if (pts_.empty()) return std::numeric_limits<double>::quiet_NaN();
  if (!(from_s <= to_s)) std::swap(from_s, to_s);
  double best = std::numeric_limits<double>::infinity(), best_t = std::clamp(from_s, start_s(), end_s());
  auto consider = [&](const TrackPoint& q, double t) {
    const double d = (q.p_W - p).squaredNorm() + w * w * (q.v_W - v).squaredNorm();
    if (d < best) best = d, best_t = t;
  };
  for (const TrackPoint& q : pts_)
    if (q.t_s >= from_s && q.t_s <= to_s) consider(q, q.t_s);
  if (!std::isfinite(best)) consider(at(best_t), best_t);  // a window between two points
  return best_t;
}

TrackController::TrackController(const TrackGains& g, const models::VehicleParams& vp)
    : g_(g), vp_(vp), mixer_(vp), torque_(vp.torque_matrix()) {}

models::Input TrackController::update(const models::State& x, const TrackPoint& r) const {
  using models::kP;
  using models::kQ;
  using models::kV;
  using models::kW;
  if (!x.allFinite()) return models::hover_input(vp_);
  const double m = vp_.mass_kg, g = vp_.gravity_mps2;
  const Eigen::Vector3d J(vp_.inertia_kgm2[0], vp_.inertia_kgm2[1], vp_.inertia_kgm2[2]);
  const Eigen::Quaterniond q(x[kQ], x[kQ + 1], x[kQ + 2], x[kQ + 3]);
  const Eigen::Vector3d w = x.segment<3>(kW);

  Eigen::Vector3d corr = g_.pos_p * (r.p_W - x.segment<3>(kP)) + g_.vel_p * (r.v_W - x.segment<3>(kV));
  if (corr.norm() > g_.correction_max_mps2) corr *= g_.correction_max_mps2 / corr.norm();
  // The thrust that gives that acceleration at the velocity now, against the modelled drag
  // (r.a_W, from the model, already carries the plan's own drag).
  const Eigen::Vector3d F =
      m * (r.a_W + corr + Eigen::Vector3d(0, 0, g) + vp_.drag_rate().cwiseProduct(x.segment<3>(kV)));
  const Eigen::Vector3d b3 = q.normalized() * Eigen::Vector3d::UnitZ();
  const double collective = std::max(F.dot(b3), 4.0 * vp_.motor_force_min_N);
  const Eigen::Quaterniond q_ref = Eigen::Quaterniond(r.q_WB[0], r.q_WB[1], r.q_WB[2], r.q_WB[3]).normalized();
  const Eigen::Vector3d b3_ref = q_ref * Eigen::Vector3d::UnitZ();
  const Eigen::Quaterniond q_sp =
      F.norm() > 1e-9 ? Eigen::Quaterniond::FromTwoVectors(b3_ref, F.normalized()) * q_ref : q_ref;
  Eigen::Quaterniond qe = q.normalized().inverse() * q_sp;
  if (qe.w() < 0) qe.coeffs() = -qe.coeffs();
  // Tilt before heading (PX4's yaw weight): the heading error counts a share only, and
  // the feedback rate is bounded, so a large error never tumbles the vehicle.
  Eigen::Vector3d e = 2.0 * qe.vec();
  e.z() *= g_.yaw_weight;
  Eigen::Vector3d w_fb = g_.att_p * e;
  if (w_fb.norm() > g_.feedback_rate_max_rps) w_fb *= g_.feedback_rate_max_rps / w_fb.norm();
  const Eigen::Vector3d w_sp = r.w_B + w_fb;

  Eigen::Vector3d wdot_ref = Eigen::Vector3d::Zero();
  if (r.u_N.allFinite()) {
    const Eigen::Vector3d tau_ref = torque_ * r.u_N;
    wdot_ref = (tau_ref - r.w_B.cross(J.cwiseProduct(r.w_B))).cwiseQuotient(J);
  }
  const Eigen::Vector3d tau = J.cwiseProduct(wdot_ref + g_.rate_p * (w_sp - w)) + w.cross(J.cwiseProduct(w));
  const MixResult mix = mixer_.mix(collective, tau);
  return mix.u_N.allFinite() ? mix.u_N : models::hover_input(vp_);
}

}  // namespace vlrr::autopilot
