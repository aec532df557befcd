# autopilot/: the autopilot baseline controller with its visibility planner, flown by the
# built-in stabilising controller of participants/lib/cascade (shared with the safety
# monitor's fallback). core/ has no DDS.

vlrr_add_library(vlrr_autopilot
  SOURCES
    core/planner.cpp
    core/autopilot_controller.cpp
  DEPS vlrr_cascade vlrr_control vlrr_models)

vlrr_add_test(test_autopilot
  SOURCES
    core/planner_test.cpp
    core/autopilot_controller_test.cpp
  DEPS vlrr_autopilot)

# The participant (same topics as vlrr-nmpc).
vlrr_add_participant(autopilot SOURCES main.cpp DEPS vlrr_autopilot vlrr_controller_node vlrr_dds)
