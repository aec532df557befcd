// Command interpretation: the operator's sentence -> what to visit and what to avoid.
//
// Inputs:  one sentence (or several), e.g. the paper's "Fly around each of the center of
//          the X on yellow objects. Avoid three legs of red tripod stands."
// Outputs: a TaskSpec: target and obstacle descriptions (colour, object, marking and
//          which part of the object is the point).
// Offline and deterministic by default (interpret_command). Bad input (no verb, nothing
// to act on, unknown words where an object should be) is a CommandError whose message
// says what was understood and what was not.
// The optional LLM backend (llm.hpp) returns the same TaskSpec.
#pragma once

#include <nlohmann/json.hpp>

#include <stdexcept>
#include <string>
#include <vector>

namespace vlrr::perception {

class CommandError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Which point of an object is "the point" the mission uses.
inline constexpr const char* kPointXCenter = "x_center";        // crossing of the X marking
inline constexpr const char* kPointFeetCenter = "feet_center";  // centre of a tripod's feet, on the floor
inline constexpr const char* kPointCenter = "center";           // centre of the object's blob

struct ObjectDescription {
  std::string color;    // a colour name of colors.hpp ("yellow"), or "" for any
  std::string object;   // "box", "object", "tripod"
  std::string marking;  // "x" or ""
  std::string point;    // kPointXCenter, kPointFeetCenter, kPointCenter
  std::string phrase;   // the words it came from
  bool operator==(const ObjectDescription& o) const {
    return color == o.color && object == o.object && marking == o.marking && point == o.point;
  }
};

struct TaskSpec {
  std::vector<ObjectDescription> targets;
  std::vector<ObjectDescription> obstacles;
};

// The deterministic offline interpreter. Throws CommandError.
TaskSpec interpret_command(const std::string& sentence);

// JSON form {targets: [{color, object, marking, point}], obstacles: [...]} (the LLM's too).
nlohmann::json task_to_json(const TaskSpec& task);
// Validates and converts; throws CommandError naming the bad field.
TaskSpec task_from_json(const nlohmann::json& j);
// One line per description, for logs and error messages.
std::string describe(const ObjectDescription& d);

}  // namespace vlrr::perception
