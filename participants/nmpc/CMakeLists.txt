# nmpc: the paper's point-to-point NMPC (Ipopt, exact sparse derivatives), its lockstep
# closed-loop runner and benchmark. core/ has no DDS; the node and main.cpp sit beside it.

vlrr_add_library(vlrr_nmpc
  SOURCES
    core/params.cpp
    core/ocp.cpp
    core/controller.cpp
    core/lockstep.cpp
  DEPS vlrr_control vlrr_models vlrr_ldl vlrr_planner vlrr_plan_certifier PkgConfig::IPOPT nlohmann_json::nlohmann_json)

vlrr_add_test(test_nmpc
  SOURCES core/nmpc_test.cpp core/kkt_ldl_test.cpp
  DEPS vlrr_nmpc
  TIMEOUT 120)

# Closed-loop lockstep flights of the paper's scenes (a few hundred solves each).
vlrr_add_test(test_nmpc_flight
  SOURCES core/nmpc_flight_test.cpp
  DEPS vlrr_nmpc
  LABELS slow
  TIMEOUT 600)

vlrr_add_benchmark(nmpc SOURCES core/nmpc_bench.cpp DEPS vlrr_nmpc)

if(VLRR_TESTS)
  target_compile_definitions(bench-nmpc PRIVATE VLRR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Development tool: fly a scene in lockstep with a preset plus YAML overrides, print JSON.
  add_executable(nmpc-fly core/fly_main.cpp)
  target_link_libraries(nmpc-fly PRIVATE vlrr_nmpc vlrr_warnings)
endif()

# The participant.
vlrr_add_participant(nmpc SOURCES main.cpp DEPS vlrr_nmpc vlrr_controller_node vlrr_dds)
