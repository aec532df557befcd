// vlrr-perception's node: MissionRequest (photo + sentence + camera) in; MissionPlan
// (targets and obstacles in world metres) and MarkerArray (rviz) out. A request that
// fails still gets a plan, with an error status and the reason: never silence.
// The logic (command interpreter, detector, camera model) is in core/.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include "participants/lib/dds/node.hpp"
#include "participants/lib/perception/detect.hpp"
#include "visualization_msgs/msg/MarkerArrayPubSubTypes.h"
#include "vlrr_msgs/msg/MissionPlanPubSubTypes.h"
#include "vlrr_msgs/msg/MissionRequestPubSubTypes.h"

namespace vlrr::perception {

struct PerceptionNodeConfig {
  DetectorParams detector;
  std::string command_backend = "offline";  // offline | llm (OpenAI-compatible server, VLRR_LLM_URL/_MODEL/_API_KEY)
  double obstacle_radius_m = 0.10;  // [m] keep-clear radius reported per obstacle (mast and what it holds)
  double obstacle_height_m = 1.8;   // [m] reported obstacle height
  double vehicle_radius_m = 0.26;   // [m] drawn around obstacles as the keep-out in the markers
  template <class V>
  void visit(V& v) {
    v("detector", detector);
    v("command_backend", command_backend, one_of({"offline", "llm"}));
    v("obstacle_radius_m", obstacle_radius_m, greater_than(0.0));
    v("obstacle_height_m", obstacle_height_m, greater_than(0.0));
    v("vehicle_radius_m", vehicle_radius_m, at_least(0.0));
  }
};

// The plan for one request (no DDS): what the node publishes, also used by tests.
vlrr_msgs::msg::dds_::MissionPlan_ make_plan(const vlrr_msgs::msg::dds_::MissionRequest_& request,
                                             const PerceptionNodeConfig& config, int64_t now_ns);
visualization_msgs::msg::dds_::MarkerArray_ make_markers(const vlrr_msgs::msg::dds_::MissionPlan_& plan,
                                                         const PerceptionNodeConfig& config, int64_t now_ns);

class PerceptionNode {
 public:
  PerceptionNode(const NodeContext& ctx, const PerceptionNodeConfig& config);
  ~PerceptionNode();

 private:
  void loop();

  NodeContext ctx_;
  PerceptionNodeConfig cfg_;
  dds::Writer<vlrr_msgs::msg::dds_::MissionPlan_>* plan_ = nullptr;
  dds::Writer<visualization_msgs::msg::dds_::MarkerArray_>* markers_ = nullptr;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<vlrr_msgs::msg::dds_::MissionRequest_> queue_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace vlrr::perception
