# safety_monitor/: the gate between controller and motors. core/ holds the state machine
# with its fallback (the built-in controller of participants/lib/cascade) and the gated
# lockstep flight; the rules it applies are participants/lib/safety. No DDS in core/.

vlrr_add_library(vlrr_safety
  SOURCES
    core/monitor.cpp
    core/gated_flight.cpp
  DEPS vlrr_safety_rules vlrr_cascade vlrr_control vlrr_models)

vlrr_add_test(test_safety
  SOURCES
    core/monitor_test.cpp
    core/property_test.cpp
    core/closed_loop_test.cpp
  DEPS vlrr_safety vlrr_autopilot)  # the closed-loop tests fly the autopilot baseline through the monitor

# The participant.
vlrr_add_participant(safety-monitor SOURCES main.cpp node.cpp DEPS vlrr_safety vlrr_convert vlrr_dds)
