// The paper's model: equilibrium, torque signs, quaternion norm, exact derivatives.
#include "models/quadrotor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace vlrr::models {
namespace {

const VehicleParams kVp{};
// The paper's model and one with linear drag (the derivatives must carry it too).
VehicleParams with_drag() {
  VehicleParams vp;
  vp.drag_coeff_N_per_mps = {0.25, 0.3, 0.35};
  return vp;
}
const VehicleParams kVehicles[] = {kVp, with_drag()};

// A generic, non-trivial state: moving, tilted, rotating.
State random_state(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  State x;
  for (int i = 0; i < kNx; ++i) x[i] = d(rng);
  x.segment<4>(kQ) += Eigen::Vector4d(2.0, 0, 0, 0);
  normalize_quaternion(x);
  x.segment<3>(kW) *= 2.0;  // up to 2 rad/s
  return x;
}
Input random_input(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> d(0.5, 3.5);
  Input u;
  for (int i = 0; i < kNu; ++i) u[i] = d(rng);
  return u;
}

TEST(Quadrotor, GivenFourMotorsAtHoverForceWhenIntegratedThenStateStaysStill) {
  const State x0 = hover_state(Eigen::Vector3d(1.0, -2.0, 1.5));
  const Input u = hover_input(kVp);
  EXPECT_DOUBLE_EQ(u[0], 0.80 * 9.81 / 4.0);
  EXPECT_LT(dynamics(kVp, x0, u).norm(), 1e-15);
  State x = x0;
  for (int i = 0; i < 200; ++i) x = rk4_step(kVp, x, u, 0.05);  // 10 s
  EXPECT_LT((x - x0).norm(), 1e-12);
}

TEST(Quadrotor, GivenNoThrustWhenEvaluatedThenGravityPullsTowardsMinusZ) {
  const State xd = dynamics(kVp, hover_state(), Input::Zero());
  EXPECT_DOUBLE_EQ(xd[kV + 2], -9.81);
  EXPECT_DOUBLE_EQ(xd[kV + 0], 0.0);
}

TEST(Quadrotor, GivenModelledDragWhenMovingThenVelocityDecaysAtDragOverMass) {
  State x = hover_state();
  x.segment<3>(kV) << 2.0, -1.0, 0.5;
  EXPECT_LT(dynamics(kVp, x, hover_input(kVp)).segment<3>(kV).norm(), 1e-12) << "the paper's model: no drag";
  const VehicleParams vp = with_drag();
  const State xd = dynamics(vp, x, hover_input(vp));
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(xd[kV + i], -vp.drag_coeff_N_per_mps[static_cast<std::size_t>(i)] / vp.mass_kg * x[kV + i], 1e-12);
}

TEST(Quadrotor, GivenTiltedVehicleWhenThrustingThenAccelerationFollowsBodyZ) {
  // Rotation of +0.3 rad about body x tilts body z towards world −y.
  State x = hover_state();
  x.segment<4>(kQ) << std::cos(0.15), std::sin(0.15), 0, 0;
  const State xd = dynamics(kVp, x, hover_input(kVp));
  EXPECT_NEAR(xd[kV + 0], 0.0, 1e-15);
  EXPECT_NEAR(xd[kV + 1], -9.81 * std::sin(0.3), 1e-12);
  EXPECT_NEAR(xd[kV + 2], 9.81 * std::cos(0.3) - 9.81, 1e-12);
}

// Each row of the paper's torque matrix, as a differential around hover, must produce
// an angular acceleration of that sign about that axis only.
TEST(Quadrotor, GivenRollPitchYawDifferentialsWhenEvaluatedThenSignsMatchPaperTorqueMatrix) {
  const double d = 0.1;
  const Input h = hover_input(kVp);
  const struct {
    Input pattern;
    int axis;
    double arm;
    double inertia;
  } cases[] = {
      {Input(-1, 1, 1, -1), 0, kVp.l_y_m, kVp.inertia_kgm2[0]},   // roll:  -l_y, l_y, l_y, -l_y
      {Input(-1, -1, 1, 1), 1, kVp.l_x_m, kVp.inertia_kgm2[1]},   // pitch: -l_x, -l_x, l_x, l_x
      {Input(1, -1, 1, -1), 2, kVp.k_t_m, kVp.inertia_kgm2[2]},   // yaw:   k_t, -k_t, k_t, -k_t
  };
  for (const auto& c : cases) {
    const State xd = dynamics(kVp, hover_state(), Input(h + d * c.pattern));
    for (int a = 0; a < 3; ++a) {
      if (a == c.axis)
        EXPECT_NEAR(xd[kW + a], 4 * d * c.arm / c.inertia, 1e-12) << "axis " << a;
      else
        EXPECT_NEAR(xd[kW + a], 0.0, 1e-12) << "axis " << a;
    }
    EXPECT_NEAR(xd[kV + 2], 0.0, 1e-12);  // differentials keep the total thrust
  }
  // One motor alone: column 1 of the matrix is (-l_y, -l_x, +k_t).
  const State xd1 = dynamics(kVp, hover_state(), Input(1, 0, 0, 0));
  EXPECT_LT(xd1[kW + 0], 0.0);
  EXPECT_LT(xd1[kW + 1], 0.0);
  EXPECT_GT(xd1[kW + 2], 0.0);
  const Eigen::Vector3d tau = kVp.torque_matrix() * Input(0.3, 1.1, 2.0, 0.7);
  const State xd2 = dynamics(kVp, hover_state(), Input(0.3, 1.1, 2.0, 0.7));
  EXPECT_NEAR(xd2[kW + 0], tau[0] / kVp.inertia_kgm2[0], 1e-12);
  EXPECT_NEAR(xd2[kW + 1], tau[1] / kVp.inertia_kgm2[1], 1e-12);
  EXPECT_NEAR(xd2[kW + 2], tau[2] / kVp.inertia_kgm2[2], 1e-12);
}

TEST(Quadrotor, GivenAnyStateWhenEvaluatedThenQuaternionRateIsOrthogonalToQuaternion) {
  std::mt19937_64 rng(1);
  for (int k = 0; k < 20; ++k) {
    const State x = random_state(rng);
    const State xd = dynamics(kVp, x, random_input(rng));
    EXPECT_NEAR(x.segment<4>(kQ).dot(xd.segment<4>(kQ)), 0.0, 1e-15);
  }
}

TEST(Quadrotor, GivenSpinningVehicleWhenStepping1sThenQuaternionNormIsPreserved) {
  State x = hover_state();
  x.segment<3>(kW) << 1.0, -2.0, 3.0;  // [rad/s], torque-free tumbling
  const Input u = hover_input(kVp);
  for (int i = 0; i < 100; ++i) x = rk4_step(kVp, x, u, 0.01);
  // Measured |1 − |q|| ≈ 1e-10 at dt = 0.01 s; bound with margin.
  EXPECT_NEAR(x.segment<4>(kQ).norm(), 1.0, 1e-8);
  x.segment<4>(kQ) *= 1.3;
  normalize_quaternion(x);
  EXPECT_NEAR(x.segment<4>(kQ).norm(), 1.0, 1e-15);
  x.segment<4>(kQ).setZero();
  normalize_quaternion(x);
  EXPECT_EQ(x.segment<4>(kQ), Eigen::Vector4d(1, 0, 0, 0));
}

TEST(Quadrotor, GivenKnownRotationWhenComparedThenAttitudeErrorIsItsAngle) {
  const Eigen::Vector4d id(1, 0, 0, 0);
  const Eigen::Vector4d rz(std::cos(0.25), 0, 0, std::sin(0.25));  // 0.5 rad about z
  EXPECT_NEAR(attitude_error_rad(id, rz), 0.5, 1e-12);
  EXPECT_NEAR(attitude_error_rad(rz, id), 0.5, 1e-12);
  EXPECT_NEAR(attitude_error_rad(rz, -rz), 0.0, 1e-7);  // q and −q are the same attitude
  EXPECT_NEAR(attitude_error_rad(2.0 * rz, rz), 0.0, 1e-7);
}

TEST(Quadrotor, GivenRandomPointsWhenDifferentiatedThenContinuousJacobiansMatchCentralDifferences) {
  for (const VehicleParams& vp : kVehicles) {
    std::mt19937_64 rng(2);
    for (int k = 0; k < 5; ++k) {
      const State x = random_state(rng);
      const Input u = random_input(rng);
      StateJacobian A;
      InputJacobian B;
      dynamics_jacobians(vp, x, u, A, B);
      const double e = 1e-6;
      for (int j = 0; j < kNx; ++j) {
        State xp = x, xm = x;
        xp[j] += e;
        xm[j] -= e;
        const State col = (dynamics(vp, xp, u) - dynamics(vp, xm, u)) / (2 * e);
        EXPECT_LT((col - A.col(j)).norm(), 1e-7) << "x column " << j;
      }
      for (int j = 0; j < kNu; ++j) {
        Input up = u, um = u;
        up[j] += e;
        um[j] -= e;
        const State col = (dynamics(vp, x, up) - dynamics(vp, x, um)) / (2 * e);
        EXPECT_LT((col - B.col(j)).norm(), 1e-7) << "u column " << j;
      }
    }
  }
}

TEST(Quadrotor, GivenRandomPointsWhenDifferentiatedThenRk4JacobiansMatchAutoDiffAndCentralDifferences) {
  for (const VehicleParams& vp : kVehicles) {
    std::mt19937_64 rng(3);
    for (double dt : {0.02, 0.1}) {
      for (int k = 0; k < 5; ++k) {
        const State x = random_state(rng);
        const Input u = random_input(rng);
        StateJacobian A, Aad;
        InputJacobian B, Bad;
        rk4_jacobians(vp, x, u, dt, A, B);
        rk4_jacobians_autodiff(vp, x, u, dt, Aad, Bad);
        EXPECT_LT((A - Aad).cwiseAbs().maxCoeff(), 1e-13);
        EXPECT_LT((B - Bad).cwiseAbs().maxCoeff(), 1e-13);
        const double e = 1e-6;
        for (int j = 0; j < kNx; ++j) {
          State xp = x, xm = x;
          xp[j] += e;
          xm[j] -= e;
          const State col = (rk4_step(vp, xp, u, dt) - rk4_step(vp, xm, u, dt)) / (2 * e);
          EXPECT_LT((col - A.col(j)).cwiseAbs().maxCoeff(), 1e-8) << "dt " << dt << " x column " << j;
        }
        for (int j = 0; j < kNu; ++j) {
          Input up = u, um = u;
          up[j] += e;
          um[j] -= e;
          const State col = (rk4_step(vp, x, up, dt) - rk4_step(vp, x, um, dt)) / (2 * e);
          EXPECT_LT((col - B.col(j)).cwiseAbs().maxCoeff(), 1e-8) << "dt " << dt << " u column " << j;
        }
      }
    }
  }
}

// ∇(λᵀ x⁺) = [A B]ᵀ λ; its central differences must give the Hessian.
Eigen::Matrix<double, kNz, 1> gradient(const VehicleParams& vp, const State& x, const Input& u, double dt, const Costate& lambda) {
  StateJacobian A;
  InputJacobian B;
  rk4_jacobians(vp, x, u, dt, A, B);
  Eigen::Matrix<double, kNz, 1> g;
  g.head<kNx>() = A.transpose() * lambda;
  g.tail<kNu>() = B.transpose() * lambda;
  return g;
}

TEST(Quadrotor, GivenRandomPointsWhenDifferentiatedTwiceThenHessianMatchesCentralDifferencesOfGradient) {
  for (const VehicleParams& vp : kVehicles) {
    std::mt19937_64 rng(4);
    std::uniform_real_distribution<double> dl(-1.0, 1.0);
    for (double dt : {0.02, 0.1}) {
      for (int k = 0; k < 4; ++k) {
        const State x = random_state(rng);
        const Input u = random_input(rng);
        Costate lambda;
        for (int i = 0; i < kNx; ++i) lambda[i] = dl(rng);
        Hessian H;
        rk4_hessian(vp, x, u, dt, lambda, H);
        EXPECT_LT((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-14);
        const double e = 1e-6;
        for (int j = 0; j < kNz; ++j) {
          State xp = x, xm = x;
          Input up = u, um = u;
          if (j < kNx) {
            xp[j] += e;
            xm[j] -= e;
          } else {
            up[j - kNx] += e;
            um[j - kNx] -= e;
          }
          const Eigen::Matrix<double, kNz, 1> col =
              (gradient(vp, xp, up, dt, lambda) - gradient(vp, xm, um, dt, lambda)) / (2 * e);
          EXPECT_LT((col - H.col(j)).cwiseAbs().maxCoeff(), 1e-8) << "dt " << dt << " column " << j;
        }
        // The combined call agrees with the separate ones.
        State xn;
        StateJacobian A, A2;
        InputJacobian B, B2;
        Hessian H2;
        rk4_derivatives(vp, x, u, dt, lambda, xn, A2, B2, H2);
        rk4_jacobians(vp, x, u, dt, A, B);
        EXPECT_EQ(xn, rk4_step(vp, x, u, dt));
        EXPECT_EQ(A, A2);
        EXPECT_EQ(B, B2);
        EXPECT_EQ(H, H2);
      }
    }
  }
}

TEST(Quadrotor, GivenHoverWhenDifferentiatedTwiceThenHessianOfLinearCostateIsZeroForPositionRows) {
  // λ on position only: x⁺_p = p + h v + h²/2 (...) — second derivatives w.r.t. p vanish.
  Costate lambda = Costate::Zero();
  lambda[kP] = 1.0;
  Hessian H;
  rk4_hessian(kVp, hover_state(), hover_input(kVp), 0.1, lambda, H);
  EXPECT_LT((H.topRows<6>().cwiseAbs().maxCoeff()), 1e-15);
}

}  // namespace
}  // namespace vlrr::models
