# vlrr_autopilot: the autopilot baseline controller with its visibility planner, flown by
# the built-in stabilising controller of participants/lib/cascade (shared with the safety
# monitor's fallback). No DDS; the participant is participants/autopilot.

vlrr_add_library(vlrr_autopilot
  SOURCES
    planner.cpp
    autopilot_controller.cpp
  DEPS vlrr_cascade vlrr_control vlrr_models)

vlrr_add_test(test_autopilot
  SOURCES
    planner_test.cpp
    autopilot_controller_test.cpp
  DEPS vlrr_autopilot)
