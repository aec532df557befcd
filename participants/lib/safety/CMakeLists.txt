# safety: the safety monitor's rules and parameters (the rollout a command must survive:
# hold, then the fallback's brake, outside every keep-out and inside the geofence), as a
# library: the monitor gates with them, and the planner's users (vlrr plan --certify, the
# NMPC's fast preset) ask them of a plan before it is flown, so both judge one geometry
# with one code. No DDS. (Namespace vlrr::safety.)
vlrr_add_library(vlrr_safety_rules
  SOURCES rules.cpp
  DEPS vlrr_cascade vlrr_control vlrr_models)

vlrr_add_test(test_safety_rules
  SOURCES rules_test.cpp
  DEPS vlrr_safety_rules)

# The rules as the planner's judge (vlrr plan --certify, the NMPC's fast preset).
vlrr_add_library(vlrr_plan_certifier
  SOURCES plan_certifier.cpp
  DEPS vlrr_safety_rules vlrr_planner)

vlrr_add_test(test_plan_follow
  SOURCES plan_follow_test.cpp
  DEPS vlrr_plan_certifier vlrr_planner vlrr_scene
  TIMEOUT 300)
if(TARGET test_plan_follow)
  target_compile_definitions(test_plan_follow PRIVATE VLRR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# What following the plan costs the monitor per tick (build/bin/bench-safety).
vlrr_add_benchmark(safety SOURCES safety_bench.cpp DEPS vlrr_plan_certifier vlrr_planner vlrr_scene)
if(TARGET bench-safety)
  target_compile_definitions(bench-safety PRIVATE VLRR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
