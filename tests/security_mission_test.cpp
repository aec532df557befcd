// The main job with DDS-Security on: `vlrr mission run --keystore K` flies the paper's
// scene 1 with every participant on its own enclave (least-privilege permissions,
// encrypted RTPS), and a participant without credentials on the same domain sees none of
// the mission's topics while it flies.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <thread>

#include <nlohmann/json.hpp>

#include "tests/support/process.hpp"

namespace vlrr {
namespace {

using testing::Process;
namespace fs = std::filesystem;

TEST(SecurityMission, GivenKeystoreThenSceneOneFliesAndOutsidersSeeNothing) {
  const fs::path base = fs::temp_directory_path() / ("vlrr_security_mission_" + std::to_string(getpid()));
  fs::remove_all(base);
  fs::create_directories(base);
  const std::string ks = (base / "keystore").string(), out = (base / "out").string();
  const std::string domain = std::to_string(testing::test_domain());
  {
    Process mk({"vlrr", "security", "create-keystore", ks, "--all"});
    ASSERT_TRUE(mk.wait(60.0));
    ASSERT_EQ(mk.exit_code(), 0) << mk.err();
  }
  Process mission({"vlrr", "mission", "run", "--scene", testing::source_dir() + "/scenes/scene1.yaml", "--out", out,
                   "--domain", domain, "--keystore", ks, "--json", "--timeout", "40", "--no-plots"});
  // While it flies: an outsider on the same domain, without credentials.
  std::this_thread::sleep_for(std::chrono::seconds(4));
  Process spy({"vlrr", "topic", "list", "--qos", testing::local_qos(), "--domain", domain, "--wait",
               "4"});
  ASSERT_TRUE(spy.wait(30.0));
  EXPECT_EQ(spy.exit_code(), 0) << spy.err();
  EXPECT_EQ(spy.out().find("/vlrr/"), std::string::npos) << "an outsider discovered:\n" << spy.out();

  ASSERT_TRUE(mission.wait(150.0)) << "vlrr mission run did not finish";
  const std::string stdout_text = mission.out();
  const auto at = stdout_text.rfind("\n{");
  const std::string line = at == std::string::npos ? stdout_text : stdout_text.substr(at + 1);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(line);
  } catch (const std::exception& e) {
    FAIL() << "no JSON result (" << e.what() << "):\n" << stdout_text << "\nstderr:\n" << mission.err();
  }
  EXPECT_EQ(mission.exit_code(), 0) << j.dump(2) << "\n" << mission.err();
  EXPECT_TRUE(j.value("success", false)) << j.dump(2);
  EXPECT_EQ(j.value("targets_reached", -1), j.value("targets_total", -2));
  EXPECT_EQ(j.value("collisions", -1), 0);
  if (!HasFailure()) fs::remove_all(base);  // kept for its logs otherwise
}

}  // namespace
}  // namespace vlrr
