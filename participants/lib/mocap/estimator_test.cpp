#include "participants/lib/mocap/estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace vlrr::mocap {
namespace {

EstimatorConfig with_filter(const std::string& f) {
  EstimatorConfig c;
  c.filter = f;
  return c;
}

const Eigen::Vector3d kV(0.8, -0.3, 0.25);          // [m/s]
const Eigen::Vector3d kW(0.4, -0.2, 1.1);           // [rad/s] body frame
const Eigen::Quaterniond kQ0(Eigen::AngleAxisd(0.9, Eigen::Vector3d(0.2, 0.5, 1).normalized()));

Eigen::Vector3d p_at(double t) { return Eigen::Vector3d(1, 2, 0.5) + kV * t; }
Eigen::Quaterniond q_at(double t) { return (kQ0 * quaternion_exp(kW * t)).normalized(); }

TEST(MocapEstimator, GivenConstantVelocityAndRateWhenFilteredThenTwistExactForEveryFilter) {
  for (const char* f : {"none", "lowpass", "alpha_beta"}) {
    StateEstimator est(with_filter(f));
    for (int k = 0; k < 200; ++k) {
      const double t = 0.01 * k;
      ASSERT_TRUE(est.update(t, p_at(t), q_at(t)));
      if (k == 0) {
        EXPECT_FALSE(est.output().twist_valid);
      }
    }
    const BodyState& s = est.output();
    ASSERT_TRUE(s.twist_valid) << f;
    EXPECT_LT((s.v_W - kV).norm(), 1e-9) << f;
    EXPECT_LT((s.w_B - kW).norm(), 1e-9) << f;
    EXPECT_TRUE(s.p_W.isApprox(p_at(1.99)));
  }
}

TEST(MocapEstimator, GivenMissingSamplesWhenDtComesFromFrameNumbersThenVelocityStaysRight) {
  StateEstimator est;
  for (int k = 0; k < 100; ++k) {
    if (k % 7 == 3 || k % 11 == 5) continue;  // dropped frames: dt = 2 or 3 frame periods
    const double t = 0.01 * k;
    est.update(t, p_at(t), q_at(t));
    if (k > 2) {
      EXPECT_LT((est.output().v_W - kV).norm(), 1e-9) << k;
      EXPECT_LT((est.output().w_B - kW).norm(), 1e-9) << k;
    }
  }
}

TEST(MocapEstimator, GivenQuaternionSignFlipsWhenFilteredThenRatesUnaffectedAndOutputHasPositiveW) {
  StateEstimator est;
  for (int k = 0; k < 100; ++k) {
    const double t = 0.01 * k;
    Eigen::Quaterniond q = q_at(t);
    if (k % 2) q.coeffs() = -q.coeffs();  // the same attitude, the other hemisphere
    est.update(t, p_at(t), q);
    EXPECT_GE(est.output().q_WB.w(), 0.0);
  }
  EXPECT_LT((est.output().w_B - kW).norm(), 1e-9);
}

TEST(MocapEstimator, GivenRotationThroughPiWhenFilteredThenRateContinuous) {
  // A fast spin about z crosses w = 0 in the quaternion; the rate must not jump.
  StateEstimator est;
  const Eigen::Vector3d w(0, 0, 6.0);
  for (int k = 0; k < 200; ++k) {
    const double t = 0.005 * k;
    est.update(t, Eigen::Vector3d::Zero(), quaternion_exp(w * t));
    if (k > 1) {
      EXPECT_LT((est.output().w_B - w).norm(), 1e-8) << k;
    }
  }
}

// Receive-time jitter: samples are taken every 10 ms but stamped with +-1.5 ms of jitter.
double jitter_rms_error(const std::string& filter, std::uint32_t seed) {
  StateEstimator est(with_filter(filter));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.0015, 0.0015);
  double sum = 0;
  int n = 0;
  for (int k = 0; k < 600; ++k) {
    const double t_true = 0.01 * k;
    est.update(t_true + jitter(rng), p_at(t_true), q_at(t_true));
    if (k >= 100) {
      sum += (est.output().v_W - kV).squaredNorm();
      ++n;
    }
  }
  return std::sqrt(sum / n);
}

TEST(MocapEstimator, GivenReceiveTimeJitterWhenFilteredThenVelocityWithinTolerance) {
  const double raw = jitter_rms_error("none", 3);
  const double lp = jitter_rms_error("lowpass", 3);
  const double ab = jitter_rms_error("alpha_beta", 3);
  EXPECT_GT(raw, 0.05 * kV.norm());  // the jitter matters for plain differences ...
  EXPECT_LT(lp, 0.5 * raw);          // ... and both filters cut it down
  EXPECT_LT(ab, 0.5 * raw);
  EXPECT_LT(ab, 0.08 * kV.norm()) << "alpha_beta rms " << ab << " raw " << raw;
  EXPECT_LT(lp, 0.08 * kV.norm()) << "lowpass rms " << lp << " raw " << raw;
}

TEST(MocapEstimator, GivenPositionNoiseWhenFilteredThenAlphaBetaBeatsFiniteDifferences) {
  auto rms = [](const std::string& filter) {
    StateEstimator est(with_filter(filter));
    std::mt19937 rng(11);
    std::normal_distribution<double> noise(0.0, 0.0003);  // 0.3 mm
    double sum = 0;
    int n = 0;
    for (int k = 0; k < 600; ++k) {
      const double t = 0.01 * k;
      const Eigen::Vector3d e(noise(rng), noise(rng), noise(rng));
      est.update(t, p_at(t) + e, q_at(t));
      if (k >= 100) {
        sum += (est.output().v_W - kV).squaredNorm();
        ++n;
      }
    }
    return std::sqrt(sum / n);
  };
  EXPECT_LT(rms("alpha_beta"), 0.6 * rms("none"));
  EXPECT_LT(rms("lowpass"), 0.6 * rms("none"));
}

TEST(MocapEstimator, GivenGapLongerThanMaxDtWhenUpdatedThenRestartsWithoutSpike) {
  StateEstimator est;
  for (int k = 0; k < 10; ++k) est.update(0.01 * k, p_at(0.01 * k), q_at(0.01 * k));
  ASSERT_TRUE(est.output().twist_valid);
  // 1 s later the body is elsewhere: no velocity from that jump
  est.update(1.09, Eigen::Vector3d(5, 5, 5), q_at(1.09));
  EXPECT_FALSE(est.output().twist_valid);
  EXPECT_TRUE(est.output().v_W.isZero());
  EXPECT_EQ(est.restarts(), 1u);
  est.update(1.10, Eigen::Vector3d(5, 5, 5) + kV * 0.01, q_at(1.10));
  EXPECT_TRUE(est.output().twist_valid);
  EXPECT_LT((est.output().v_W - kV).norm(), 1e-9);
}

TEST(MocapEstimator, GivenTimeGoingBackwardsWhenUpdatedThenRestarts) {
  StateEstimator est;
  est.update(1.0, p_at(1.0), q_at(1.0));
  est.update(1.01, p_at(1.01), q_at(1.01));
  est.update(0.5, p_at(0.5), q_at(0.5));
  EXPECT_FALSE(est.output().twist_valid);
}

TEST(MocapEstimator, GivenRepeatedTimestampWhenUpdatedThenTwistKeptAndPoseTaken) {
  StateEstimator est;
  for (int k = 0; k < 5; ++k) est.update(0.01 * k, p_at(0.01 * k), q_at(0.01 * k));
  const Eigen::Vector3d v = est.output().v_W;
  est.update(0.04, p_at(0.04) + Eigen::Vector3d(0.001, 0, 0), q_at(0.04));
  EXPECT_TRUE(est.output().v_W.isApprox(v));
  EXPECT_NEAR(est.output().p_W.x(), p_at(0.04).x() + 0.001, 1e-12);
}

TEST(MocapEstimator, GivenNonFiniteInputWhenUpdatedThenRejectedAndReset) {
  StateEstimator est;
  est.update(0.0, p_at(0), q_at(0));
  est.update(0.01, p_at(0.01), q_at(0.01));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(est.update(0.02, Eigen::Vector3d(nan, 0, 0), q_at(0.02)));
  EXPECT_FALSE(est.update(nan, p_at(0.02), q_at(0.02)));
  EXPECT_FALSE(est.update(0.02, p_at(0.02), Eigen::Quaterniond(0, 0, 0, 0)));
  EXPECT_FALSE(est.output().twist_valid);
}

TEST(MocapEstimator, GivenQuaternionHelpersWhenRoundTrippedThenInverse) {
  const Eigen::Vector3d r(0.3, -1.2, 2.0);
  EXPECT_TRUE(quaternion_log(quaternion_exp(r)).isApprox(r, 1e-12));
  EXPECT_TRUE(quaternion_log(Eigen::Quaterniond(-quaternion_exp(r).coeffs())).isApprox(r, 1e-12));
  EXPECT_TRUE(quaternion_log(Eigen::Quaterniond::Identity()).isZero());
}

}  // namespace
}  // namespace vlrr::mocap
