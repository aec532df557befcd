#include "participants/lib/perception/command.hpp"

#include <gtest/gtest.h>

namespace vlrr::perception {
namespace {

const ObjectDescription kYellowX{"yellow", "object", "x", kPointXCenter, ""};
const ObjectDescription kRedTripod{"red", "tripod", "", kPointFeetCenter, ""};

std::string error_of(const std::string& s) {
  try {
    interpret_command(s);
  } catch (const CommandError& e) {
    return e.what();
  }
  return "";
}

TEST(Command, GivenPaperCommandWhenInterpretedThenYellowXTargetsAndRedTripodFeet) {
  const TaskSpec t = interpret_command(
      "Fly around each of the center of the X on yellow objects. Avoid three legs of red tripod stands.");
  ASSERT_EQ(t.targets.size(), 1u);
  ASSERT_EQ(t.obstacles.size(), 1u);
  EXPECT_EQ(t.targets[0], kYellowX);
  EXPECT_EQ(t.obstacles[0], kRedTripod);
}

TEST(Command, GivenVerbVariantsWhenInterpretedThenSameTask) {
  for (const char* s : {"Visit the yellow boxes marked with an X. Stay clear of the red tripods.",
                        "Go to the centre of the X on every yellow box, and don't hit the red tripod stands!",
                        "fly over each yellow object with a cross; steer clear of red tripod stands",
                        "Inspect the X on the yellow box and avoid the red tripod.",
                        "Check the centers of the Xs on the yellow crates, keep away from the legs of the red stands.",
                        "Please navigate to the yellow X-marked objects. Do not crash into the red tripods."}) {
    const TaskSpec t = interpret_command(s);
    ASSERT_EQ(t.targets.size(), 1u) << s;
    ASSERT_EQ(t.obstacles.size(), 1u) << s;
    EXPECT_EQ(t.targets[0].color, "yellow") << s;
    EXPECT_EQ(t.targets[0].marking, "x") << s;
    EXPECT_EQ(t.targets[0].point, kPointXCenter) << s;
    EXPECT_EQ(t.obstacles[0], kRedTripod) << s;
  }
}

TEST(Command, GivenSeveralClausesWhenInterpretedThenEachDescriptionOnce) {
  const TaskSpec t = interpret_command(
      "Go to every yellow box marked with an X, then inspect the X on each of them. Don't hit the red tripod stands; "
      "avoid their legs.");
  ASSERT_EQ(t.targets.size(), 1u);
  EXPECT_EQ(t.targets[0].point, kPointXCenter);
  ASSERT_EQ(t.obstacles.size(), 1u);
  EXPECT_EQ(t.obstacles[0], kRedTripod);
}

TEST(Command, GivenTwoTargetKindsWhenInterpretedThenBoth) {
  const TaskSpec t = interpret_command("Visit the yellow boxes with an X and the blue boxes, then avoid the red tripods.");
  ASSERT_EQ(t.targets.size(), 2u);
  EXPECT_EQ(t.targets[1].color, "blue");
  EXPECT_EQ(t.targets[1].object, "box");
  EXPECT_EQ(t.targets[1].point, kPointCenter);
}

TEST(Command, GivenNoObstacleClauseWhenInterpretedThenNoObstacles) {
  const TaskSpec t = interpret_command("Fly to the X on the yellow object.");
  EXPECT_EQ(t.targets.size(), 1u);
  EXPECT_TRUE(t.obstacles.empty());
}

TEST(Command, GivenUnmappableSentenceThenErrorSaysWhatWasAndWasNotUnderstood) {
  const std::string e1 = error_of("Make me a sandwich.");
  EXPECT_NE(e1.find("no action found"), std::string::npos) << e1;
  EXPECT_NE(e1.find("sandwich"), std::string::npos) << e1;
  const std::string e2 = error_of("Visit the yellow boxes with an X. Avoid the flamingos.");
  EXPECT_NE(e2.find("understood targets [yellow box with X -> x_center]"), std::string::npos) << e2;
  EXPECT_NE(e2.find("not understood: 'flamingos (after 'avoid')'"), std::string::npos) << e2;
  const std::string e3 = error_of("Avoid the red tripods.");
  EXPECT_NE(e3.find("no target to visit"), std::string::npos) << e3;
  EXPECT_NE(e3.find("obstacles [red tripod -> feet_center]"), std::string::npos) << e3;
  EXPECT_NE(error_of("").find("empty command"), std::string::npos);
  EXPECT_NE(error_of("Visit.").find("nothing to visit"), std::string::npos);
}

TEST(Command, GivenTaskWhenToJsonAndBackThenEqual) {
  const TaskSpec t = interpret_command("Fly around each of the center of the X on yellow objects. Avoid three legs of red tripod stands.");
  const TaskSpec b = task_from_json(task_to_json(t));
  ASSERT_EQ(b.targets.size(), 1u);
  EXPECT_EQ(b.targets[0], t.targets[0]);
  EXPECT_EQ(b.obstacles[0], t.obstacles[0]);
}

TEST(Command, GivenBadTaskJsonThenErrorNamesField) {
  const auto err = [](const char* s) {
    try {
      task_from_json(nlohmann::json::parse(s));
    } catch (const CommandError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(err(R"({"obstacles": []})").find("missing 'targets'"), std::string::npos);
  EXPECT_NE(err(R"({"targets": [{"color": "magenta", "object": "box"}]})").find("targets[0].color: unknown colour"), std::string::npos);
  EXPECT_NE(err(R"({"targets": [{"object": "spaceship"}]})").find("targets[0].object must be"), std::string::npos);
  EXPECT_NE(err(R"({"targets": [{"object": "box", "point": "x_center"}]})").find("needs marking"), std::string::npos);
  EXPECT_NE(err(R"({"targets": [], "extra": 1})").find("unknown key 'extra'"), std::string::npos);
  EXPECT_NE(err(R"({"targets": "yellow"})").find("must be a list"), std::string::npos);
  EXPECT_NE(err(R"([1, 2])").find("expected an object"), std::string::npos);
}

}  // namespace
}  // namespace vlrr::perception
