// vlrr-viz in its own process: TF from odometry, the trail, the photo and the camera frame.
#include <gtest/gtest.h>
#include <signal.h>

#include <mutex>

#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "nav_msgs/msg/PathPubSubTypes.h"
#include "participants/lib/dds/dds.hpp"
#include "participants/lib/base/topics.hpp"
#include "sensor_msgs/msg/CompressedImagePubSubTypes.h"
#include "tests/support/process.hpp"
#include "tests/support/dds_options.hpp"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"
#include "vlrr_msgs/msg/MissionRequestPubSubTypes.h"

namespace vlrr {
namespace {

using testing::Process;

struct Rig {
  dds::Participant part;
  dds::Writer<nav_msgs::msg::dds_::Odometry_>& odom;
  dds::Writer<vlrr_msgs::msg::dds_::MissionRequest_>& request;
  std::mutex m;
  std::vector<tf2_msgs::msg::dds_::TFMessage_> tf, tf_static;
  std::vector<nav_msgs::msg::dds_::Path_> trail;
  std::vector<sensor_msgs::msg::dds_::CompressedImage_> photo;
  Process viz;

  Rig()
      : part("test_viz", testing::local_qos_options()),
        odom(part.writer<nav_msgs::msg::dds_::Odometry_PubSubType>(topics::odom())),
        request(part.writer<vlrr_msgs::msg::dds_::MissionRequest_PubSubType>(topics::mission_request())),
        viz({"vlrr-viz", "--qos", testing::local_qos(), "--domain",
             std::to_string(testing::test_domain()), "--log-level", "warn"}) {
    auto keep = [this](auto& v) {
      return [this, &v](const auto& s, const dds::SampleMeta&) {
        std::lock_guard<std::mutex> l(m);
        v.push_back(s);
      };
    };
    part.reader<tf2_msgs::msg::dds_::TFMessage_PubSubType>(topics::tf(), keep(tf));
    part.reader<tf2_msgs::msg::dds_::TFMessage_PubSubType>(topics::tf_static(), keep(tf_static));
    part.reader<nav_msgs::msg::dds_::Path_PubSubType>(topics::viz_trail(), keep(trail));
    part.reader<sensor_msgs::msg::dds_::CompressedImage_PubSubType>(topics::viz_photo(), keep(photo));
  }
  ~Rig() {
    viz.signal(SIGTERM);
    viz.wait(10.0);
  }
  template <class V>
  bool wait_for(V& v, std::size_t n, const std::function<void()>& each = {}) {
    return testing::eventually(
        [&] {
          if (each) each();
          std::lock_guard<std::mutex> l(m);
          return v.size() >= n;
        },
        20.0);
  }
};

nav_msgs::msg::dds_::Odometry_ odom_at(double x, double y, double z, int32_t sec) {
  nav_msgs::msg::dds_::Odometry_ o;
  o.header().frame_id("world");
  o.header().stamp().sec(sec);
  o.header().stamp().nanosec(250000000u);
  o.child_frame_id("base_link");
  o.pose().pose().position().x(x);
  o.pose().pose().position().y(y);
  o.pose().pose().position().z(z);
  // 90 degrees about z
  o.pose().pose().orientation().z(std::sqrt(0.5));
  o.pose().pose().orientation().w(std::sqrt(0.5));
  return o;
}

// GIVEN odometry at a pose WHEN vlrr-viz runs THEN /tf carries world -> base_link with that
// pose and stamp, and /tf_static world -> mocap (identity) is there for a late joiner.
TEST(VizNode, GivenOdometryThenTfCarriesTheSamePoseAndStamp) {
  Rig r;
  ASSERT_TRUE(r.wait_for(r.tf_static, 1)) << r.viz.err();
  ASSERT_TRUE(r.odom.wait_for_matched(1, 20.0));
  const auto o = odom_at(1.5, -0.75, 1.25, 42);
  ASSERT_TRUE(r.wait_for(r.tf, 1, [&] { r.odom.write(o); })) << r.viz.err();
  std::lock_guard<std::mutex> l(r.m);
  ASSERT_EQ(r.tf.front().transforms().size(), 1u);
  const auto& t = r.tf.front().transforms()[0];
  EXPECT_EQ(t.header().frame_id(), "world");
  EXPECT_EQ(t.child_frame_id(), "base_link");
  EXPECT_EQ(t.header().stamp().sec(), 42);
  EXPECT_EQ(t.header().stamp().nanosec(), 250000000u);
  EXPECT_DOUBLE_EQ(t.transform().translation().x(), 1.5);
  EXPECT_DOUBLE_EQ(t.transform().translation().y(), -0.75);
  EXPECT_DOUBLE_EQ(t.transform().translation().z(), 1.25);
  EXPECT_DOUBLE_EQ(t.transform().rotation().z(), std::sqrt(0.5));
  EXPECT_DOUBLE_EQ(t.transform().rotation().w(), std::sqrt(0.5));
  const auto& s = r.tf_static.front().transforms();
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].header().frame_id(), "world");
  EXPECT_EQ(s[0].child_frame_id(), "mocap");
  EXPECT_DOUBLE_EQ(s[0].transform().rotation().w(), 1.0);
}

// GIVEN the vehicle moving along x WHEN vlrr-viz runs THEN the trail holds those positions in order.
TEST(VizNode, GivenMovingVehicleThenTrailHoldsTheFlownPositions) {
  Rig r;
  ASSERT_TRUE(r.odom.wait_for_matched(1, 20.0)) << r.viz.err();
  int k = 0;
  ASSERT_TRUE(testing::eventually(
      [&] {
        r.odom.write(odom_at(0.1 * k++, 0.0, 1.0, 1));  // best effort: the first may go before the match
        std::lock_guard<std::mutex> l(r.m);
        return !r.trail.empty() && r.trail.back().poses().size() >= 5;
      },
      20.0))
      << r.viz.err();
  std::lock_guard<std::mutex> l(r.m);
  const auto& poses = r.trail.back().poses();
  EXPECT_EQ(r.trail.back().header().frame_id(), "world");
  for (std::size_t i = 1; i < poses.size(); ++i)
    EXPECT_GT(poses[i].pose().position().x(), poses[i - 1].pose().position().x());
  EXPECT_DOUBLE_EQ(poses.front().pose().position().z(), 1.0);
}

// GIVEN a mission request WHEN vlrr-viz gets it THEN the photo is republished byte for byte
// in the camera frame, and /tf_static gains world -> camera looking straight down.
TEST(VizNode, GivenMissionRequestThenPhotoAndCameraFrameArePublished) {
  Rig r;
  ASSERT_TRUE(r.request.wait_for_matched(1, 20.0)) << r.viz.err();
  vlrr_msgs::msg::dds_::MissionRequest_ req;
  req.request_id("r1");
  req.image().format("png");
  for (int i = 0; i < 5000; ++i) req.image().data().push_back(static_cast<uint8_t>(i * 13));
  req.camera().position_x_m(0.25);
  req.camera().position_y_m(-0.5);
  req.camera().height_m(3.0);
  r.request.write(req);
  ASSERT_TRUE(r.wait_for(r.photo, 1)) << r.viz.err();
  ASSERT_TRUE(testing::eventually(
      [&] {
        std::lock_guard<std::mutex> l(r.m);
        return !r.tf_static.empty() && r.tf_static.back().transforms().size() == 2;
      },
      20.0));
  std::lock_guard<std::mutex> l(r.m);
  EXPECT_EQ(r.photo.front().data(), req.image().data());
  EXPECT_EQ(r.photo.front().format(), "png");
  EXPECT_EQ(r.photo.front().header().frame_id(), "camera");
  const auto& cam = r.tf_static.back().transforms()[1];
  EXPECT_EQ(cam.child_frame_id(), "camera");
  EXPECT_DOUBLE_EQ(cam.transform().translation().x(), 0.25);
  EXPECT_DOUBLE_EQ(cam.transform().translation().y(), -0.5);
  EXPECT_DOUBLE_EQ(cam.transform().translation().z(), 3.0);
  // R_WC = diag(1, -1, -1): a half turn about x.
  EXPECT_NEAR(std::abs(cam.transform().rotation().x()), 1.0, 1e-12);
  EXPECT_NEAR(cam.transform().rotation().w(), 0.0, 1e-12);
}

}  // namespace
}  // namespace vlrr
