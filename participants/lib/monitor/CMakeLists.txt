# vlrr_safety: the safety monitor's state machine with its fallback (the built-in controller
# of participants/lib/cascade) and the gated lockstep flight; the rules it applies are
# participants/lib/safety. No DDS; the participant is participants/safety_monitor.

vlrr_add_library(vlrr_safety
  SOURCES
    monitor.cpp
    gated_flight.cpp
  DEPS vlrr_safety_rules vlrr_cascade vlrr_control vlrr_models)

vlrr_add_test(test_safety
  SOURCES
    monitor_test.cpp
    property_test.cpp
    closed_loop_test.cpp
  DEPS vlrr_safety vlrr_autopilot)  # the closed-loop tests fly the autopilot baseline through the monitor
