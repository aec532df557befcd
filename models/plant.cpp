#include "models/plant.hpp"

#include <cvode/cvode.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vlrr::models {

namespace {
constexpr int kNp = kNx + kNu;  // plant state: model state + four motor forces
using PlantState = Eigen::Matrix<double, kNp, 1>;
using PlantJacobian = Eigen::Matrix<double, kNp, kNp>;
constexpr double kFloorEps_m = 1e-9;
}  // namespace

struct Plant::System final : OdeSystem {
  VehicleParams vp;
  PlantParams pp;
  Input u = Input::Zero();  // motor force set-point held over the step [N]
  bool resting = false;     // on the floor, thrust below weight: pose held

  // The vehicle's drag as the controllers model it is not the plant's: the plant's truth is
  // pp.drag_coeff_N_per_mps, so the model's own drag is zeroed here.
  System(const VehicleParams& v, const PlantParams& p) : vp(v), pp(p) { vp.drag_coeff_N_per_mps = {0.0, 0.0, 0.0}; }
  int size() const override { return kNp; }
  int upper_bandwidth() const override { return kNp - 1; }  // v' and w' depend on the motor states
  int lower_bandwidth() const override { return 3; }

  bool rhs(double, const double* yp, double* dp) override {
    const Eigen::Map<const PlantState> y(yp);
    Eigen::Map<PlantState> d(dp);
    const Input T = y.tail<kNu>();
    if (resting) {
      d.head<kNx>().setZero();
    } else {
      d.head<kNx>() = dynamics(vp, State(y.head<kNx>()), T);
      if (pp.drag_enabled)
        for (int i = 0; i < 3; ++i) d[kV + i] -= pp.drag_coeff_N_per_mps[static_cast<std::size_t>(i)] * y[kV + i] / vp.mass_kg;
    }
    if (pp.motor_lag_enabled)
      d.tail<kNu>() = (u - T) / pp.motor_time_constant_s;
    else
      d.tail<kNu>().setZero();
    return true;
  }

  bool jacobian(double, const double* yp, double* jp) override {
    const Eigen::Map<const PlantState> y(yp);
    Eigen::Map<PlantJacobian> J(jp);
    J.setZero();
    if (!resting) {
      StateJacobian A;
      InputJacobian B;
      dynamics_jacobians(vp, State(y.head<kNx>()), Input(y.tail<kNu>()), A, B);
      J.topLeftCorner<kNx, kNx>() = A;
      J.topRightCorner<kNx, kNu>() = B;
      if (pp.drag_enabled)
        for (int i = 0; i < 3; ++i) J(kV + i, kV + i) -= pp.drag_coeff_N_per_mps[static_cast<std::size_t>(i)] / vp.mass_kg;
    }
    if (pp.motor_lag_enabled) J.bottomRightCorner<kNu, kNu>().diagonal().setConstant(-1.0 / pp.motor_time_constant_s);
    return true;
  }
};

Plant::Plant(const PlantParams& params, const VehicleParams& vehicle, std::uint64_t seed)
    : params_(params), vehicle_(vehicle), seed_(seed), rng_(seed) {
  if (params_.motor_lag_enabled && !(params_.motor_time_constant_s > 0))
    throw std::invalid_argument("Plant: motor_time_constant_s must be > 0");
  if (!(params_.thrust_noise_std_N >= 0)) throw std::invalid_argument("Plant: thrust_noise_std_N must be >= 0");
  for (double d : params_.drag_coeff_N_per_mps)
    if (!(d >= 0)) throw std::invalid_argument("Plant: drag_coeff_N_per_mps must be >= 0");
  system_ = std::make_unique<System>(vehicle_, params_);
  solver_ = std::make_unique<CvodeSolver>(*system_, params_.cvode);
  events_.reserve(64);
  reset(hover_state());
}

Plant::~Plant() = default;

void Plant::set_obstacles(std::vector<world::Obstacle> obstacles) {
  obstacles_ = std::move(obstacles);
  touching_.assign(obstacles_.size(), 0);
  min_clearance_m_ = std::min(min_clearance_m_, clearance_m(x_.segment<3>(kP)));
}

void Plant::reset(const State& x0) {
  const Input hover = Input::Constant(
      std::clamp(vehicle_.hover_force_N(), vehicle_.motor_force_min_N, vehicle_.motor_force_max_N));
  reset(x0, hover);
}

void Plant::reset(const State& x0, const Input& motor_forces_N) {
  x_ = x0;
  normalize_quaternion(x_);
  if (params_.floor_enabled && x_[kP + 2] < 0.0) {
    x_[kP + 2] = 0.0;
    x_[kV + 2] = std::max(x_[kV + 2], 0.0);
  }
  motors_ = motor_forces_N;
  t_s_ = 0.0;
  on_floor_ = params_.floor_enabled && x_[kP + 2] <= kFloorEps_m;
  rng_.seed(seed_);
  noise_.reset();
  events_.clear();
  touching_.assign(obstacles_.size(), 0);
  min_clearance_m_ = std::numeric_limits<double>::infinity();
  check_contacts();
}

IntegrationStatus Plant::step(const Input& u_cmd_N, double dt_s) {
  IntegrationStatus st;
  if (!(dt_s > 0) || !std::isfinite(dt_s)) {
    st.ok = false;
    st.flag = CV_ILL_INPUT;
    st.message = "Plant::step: dt_s must be a positive finite number";
    return st;
  }
  if (!u_cmd_N.allFinite()) {
    st.ok = false;
    st.flag = CV_ILL_INPUT;
    st.message = "Plant::step: motor command is not finite";
    return st;
  }
  Input u = u_cmd_N;
  if (params_.thrust_noise_enabled && params_.thrust_noise_std_N > 0)
    for (int i = 0; i < kNu; ++i) u[i] += params_.thrust_noise_std_N * noise_(rng_);
  for (int i = 0; i < kNu; ++i) u[i] = std::clamp(u[i], vehicle_.motor_force_min_N, vehicle_.motor_force_max_N);

  PlantState y;
  y.head<kNx>() = x_;
  y.tail<kNu>() = params_.motor_lag_enabled ? motors_ : u;

  // Resting on the floor: the floor carries the vehicle while thrust cannot lift it.
  const State& x = x_;
  const double r33 = 1.0 - 2.0 * (x[kQ + 1] * x[kQ + 1] + x[kQ + 2] * x[kQ + 2]);
  const double lift_N = y.tail<kNu>().sum() * r33;
  const bool resting = params_.floor_enabled && x[kP + 2] <= kFloorEps_m && x[kV + 2] <= 0.0 &&
                       lift_N <= vehicle_.weight_N();
  if (resting) {
    y.segment<3>(kV).setZero();
    y.segment<3>(kW).setZero();
  }
  system_->u = u;
  system_->resting = resting;

  st = solver_->integrate(y.data(), 0.0, dt_s);
  if (!st) return st;

  x_ = y.head<kNx>();
  normalize_quaternion(x_);
  motors_ = y.tail<kNu>();
  if (params_.floor_enabled && x_[kP + 2] < 0.0) {
    x_[kP + 2] = 0.0;                           // never below the floor
    x_[kV + 2] = std::max(x_[kV + 2], 0.0);     // inelastic touch-down
  }
  on_floor_ = params_.floor_enabled && x_[kP + 2] <= kFloorEps_m;
  t_s_ += dt_s;
  check_contacts();
  return st;
}

double Plant::clearance_m(const Eigen::Vector3d& p_W) const {
  return world::clearance_m(obstacles_, p_W, vehicle_.radius_m);
}

bool Plant::in_collision() const {
  return std::any_of(touching_.begin(), touching_.end(), [](char c) { return c != 0; });
}

void Plant::check_contacts() {
  const Eigen::Vector3d p = x_.segment<3>(kP);
  min_clearance_m_ = std::min(min_clearance_m_, clearance_m(p));
  if (!params_.collisions_enabled) return;
  for (std::size_t i = 0; i < obstacles_.size(); ++i) {
    const bool touching = world::in_contact(obstacles_[i], p, vehicle_.radius_m);
    if (touching && !touching_[i]) {
      CollisionEvent e;
      e.t_s = t_s_;
      e.obstacle = static_cast<int>(i);
      e.p_W = p;
      events_.push_back(e);
    }
    touching_[i] = touching ? 1 : 0;
  }
}

}  // namespace vlrr::models
