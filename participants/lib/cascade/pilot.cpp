#include "participants/lib/cascade/pilot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vlrr::autopilot {

using models::kP;
using models::kQ;
using models::kV;

const char* mode_name(Mode m) {
  switch (m) {
    case Mode::kIdle: return "idle";
    case Mode::kHold: return "hold";
    case Mode::kLand: return "land";
    case Mode::kLanded: return "landed";
    case Mode::kFollow: return "follow";
    case Mode::kBrake: return "brake";
    case Mode::kTrack: return "track";
  }
  return "?";
}

namespace {
double yaw_of_state(const models::State& x) {
  const Eigen::Vector4d q = x.segment<4>(kQ);
  const double y = yaw_of(q);
  return std::isfinite(y) ? y : 0.0;
}
}  // namespace

Pilot::Pilot(const PilotParams& p, const models::VehicleParams& vp)
    : p_(p), vp_(vp), cascade_(p.cascade, vp), tracker_(p.track, vp) {}

void Pilot::idle() { mode_ = Mode::kIdle; }

void Pilot::hold(const Eigen::Vector3d& p_W, const models::State& x) { hold(p_W, x, p_.hold_smoothing); }

void Pilot::hold(const Eigen::Vector3d& p_W, const models::State& x, const SmoothingLimits& limits) {
  cascade_.reset(x);  // the smoother starts from the vehicle's velocity (bumpless brake)
  cascade_.set_smoothing(limits);
  hold_p_ = p_W.allFinite() ? p_W : Eigen::Vector3d(x.segment<3>(kP));
  yaw_sp_ = yaw_of_state(x);
  mode_ = Mode::kHold;
}

void Pilot::brake(const models::State& x, const SmoothingLimits& limits, HoldPointFn hold_point_of) {
  cascade_.reset(x);  // the smoother starts from the vehicle's velocity (bumpless brake)
  cascade_.set_smoothing(limits);
  hold_point_of_ = std::move(hold_point_of);
  brake_acc_mps2_ = limits.acc_hor_mps2;
  const Eigen::Vector3d p = x.segment<3>(kP);
  hold_p_ = hold_point_of_ ? hold_point_of_(p) : p;
  if (!hold_p_.allFinite()) hold_p_ = p;
  yaw_sp_ = yaw_of_state(x);
  mode_ = Mode::kBrake;
}

void Pilot::land(const models::State& x) {
  if (mode_ == Mode::kLand || mode_ == Mode::kLanded) return;
  cascade_.reset(x);
  cascade_.set_smoothing(p_.hold_smoothing);
  hold_p_ = x.segment<3>(kP);
  yaw_sp_ = yaw_of_state(x);
  landed_for_s_ = 0.0;
  mode_ = Mode::kLand;
}

void Pilot::follow(std::vector<Waypoint> waypoints, const models::State& x, double t_s) {
  cascade_.reset(x);
  route_ = std::move(waypoints);
  wp_index_ = 0;
  route_done_ = route_.empty();
  yaw_sp_ = yaw_of_state(x);
  leg_from_ = x.segment<3>(kP);
  hold_p_ = leg_from_;
  mode_ = Mode::kFollow;
  if (!route_done_) start_leg(t_s);
}

void Pilot::track(std::shared_ptr<const TrackPlan> plan, double plan_t_s, const models::State& x, double t_s) {
  cascade_.reset(x);
  if (!plan || plan->empty() || !std::isfinite(plan_t_s)) {
    hold(x.segment<3>(kP), x);
    return;
  }
  plan_ = std::move(plan);
  plan_offset_s_ = plan_t_s - t_s;
  yaw_sp_ = yaw_of_state(x);
  hold_p_ = plan_->at(plan_->end_s()).p_W;
  mode_ = Mode::kTrack;
}

double Pilot::track_time_s(double t_s) const {
  return mode_ == Mode::kTrack ? t_s + plan_offset_s_ : std::numeric_limits<double>::quiet_NaN();
}

void Pilot::start_leg(double t_s) {
  leg_ = StraightLeg(leg_from_, route_[static_cast<std::size_t>(wp_index_)].p_W, p_.trajectory);
  leg_t0_ = t_s;
}

double Pilot::step_dt(double t_s) {
  double dt = have_t_ ? t_s - t_prev_ : 0.01;
  if (!(dt > 1e-4) || !std::isfinite(dt)) dt = 1e-4;
  dt = std::min(dt, 0.05);
  t_prev_ = t_s;
  have_t_ = true;
  return dt;
}

models::Input Pilot::update(double t_s, const models::State& x) {
  const double dt = step_dt(t_s);
  const models::Input off = models::Input::Constant(vp_.motor_force_min_N);
  if (!x.allFinite()) {
    // Nothing sensible to control against: hover forces keep a level vehicle in the air.
    return mode_ == Mode::kIdle || mode_ == Mode::kLanded ? off : models::hover_input(vp_);
  }
  Setpoint sp;
  sp.yaw_rad = yaw_sp_;
  switch (mode_) {
    case Mode::kIdle:
    case Mode::kLanded:
      cascade_.reset(x);
      return off;
    case Mode::kBrake: {
      // The full deceleration against the horizontal velocity as the feed-forward, no
      // velocity error (the velocity setpoint is the vehicle's own), so the brake neither
      // ramps in nor fades out as a velocity loop's exponential tail would; below
      // brake_acc · brake_fade_s of speed it fades linearly, so the vehicle levels as it stops.
      const Eigen::Vector2d v = x.segment<2>(kV);
      const double speed = v.norm();
      if (speed > p_.brake_stop_speed_mps) {
        const double a = std::min(brake_acc_mps2_, speed / p_.brake_fade_s);
        sp.p_W = Eigen::Vector3d(kNaN, kNaN, hold_p_.z());
        sp.v_W = Eigen::Vector3d(v.x(), v.y(), 0.0);
        sp.a_W = Eigen::Vector3d(-a * v.x() / speed, -a * v.y() / speed, 0.0);
        sp.smooth = false;
        break;
      }
    }
      {  // stopped: hover here (or where hold_point_of says), bumpless (the smoother goes on)
        const Eigen::Vector3d p(x[kP], x[kP + 1], hold_p_.z());
        const Eigen::Vector3d h = hold_point_of_ ? hold_point_of_(p) : p;
        hold_p_ = h.allFinite() ? h : p;
        mode_ = Mode::kHold;
      }
      [[fallthrough]];
    case Mode::kHold:
      sp.p_W = hold_p_;
      sp.smooth = true;
      break;
    case Mode::kLand: {
      sp.p_W = Eigen::Vector3d(hold_p_.x(), hold_p_.y(), kNaN);
      sp.v_W = Eigen::Vector3d(0, 0, -p_.land.land_speed_mps);
      sp.smooth = true;
      const double h = x[kP + 2] - p_.land.floor_z_m;
      const double speed = x.segment<3>(kV).norm();
      if (h < p_.land.landed_height_m && speed < p_.land.landed_speed_mps)
        landed_for_s_ += dt;
      else
        landed_for_s_ = 0.0;
      if (landed_for_s_ >= p_.land.landed_time_s) {
        mode_ = Mode::kLanded;
        return off;
      }
      break;
    }
    case Mode::kTrack:  // past the plan's end, its last point at rest: a hover there
      last_ = CascadeOutput{};
      last_.u_N = tracker_.update(x, plan_->at(t_s + plan_offset_s_));
      return last_.u_N;
    case Mode::kFollow: {
      if (!route_done_) {
        const Waypoint& wp = route_[static_cast<std::size_t>(wp_index_)];
        const bool profile_done = t_s - leg_t0_ >= leg_.duration_s();
        const bool within = (x.segment<3>(kP) - wp.p_W).norm() <= p_.trajectory.acceptance_radius_m;
        if (profile_done && within) {
          leg_from_ = wp.p_W;
          hold_p_ = wp.p_W;
          if (++wp_index_ >= static_cast<int>(route_.size())) {
            route_done_ = true;
            wp_index_ = static_cast<int>(route_.size()) - 1;
          } else {
            start_leg(t_s);
          }
        }
      }
      if (route_done_) {
        sp.p_W = route_.empty() ? hold_p_ : route_.back().p_W;
      } else {
        const LegSample s = leg_.at(t_s - leg_t0_);
        sp.p_W = s.p_W;
        sp.v_W = s.v_W;
        sp.a_W = s.a_W;
      }
      break;
    }
  }
  last_ = cascade_.update(dt, x, sp);
  return last_.u_N;
}

std::vector<control::PathPoint> Pilot::reference(double t_s, double horizon_s, double dt_s) const {
  std::vector<control::PathPoint> out;
  if (mode_ == Mode::kHold) {
    control::PathPoint pt;
    pt.t_s = t_s;
    pt.p_W = hold_p_;
    out.push_back(pt);
    return out;
  }
  if (mode_ != Mode::kFollow || !(dt_s > 0)) return out;
  if (route_done_) {
    control::PathPoint pt;
    pt.t_s = t_s;
    pt.p_W = route_.empty() ? hold_p_ : route_.back().p_W;
    out.push_back(pt);
    return out;
  }
  // The current leg ahead, then the following legs as if each started when the previous ended.
  int idx = wp_index_;
  StraightLeg leg = leg_;
  double t0 = leg_t0_;
  for (double t = t_s; t <= t_s + horizon_s + 1e-9; t += dt_s) {
    while (t - t0 > leg.duration_s() && idx + 1 < static_cast<int>(route_.size())) {
      t0 += leg.duration_s();
      leg = StraightLeg(route_[static_cast<std::size_t>(idx)].p_W, route_[static_cast<std::size_t>(idx + 1)].p_W,
                        p_.trajectory);
      ++idx;
    }
    control::PathPoint pt;
    pt.t_s = t;
    pt.p_W = leg.at(t - t0).p_W;
    out.push_back(pt);
  }
  return out;
}

}  // namespace vlrr::autopilot
