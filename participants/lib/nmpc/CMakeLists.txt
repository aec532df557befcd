# nmpc: the paper's point-to-point NMPC (Ipopt, exact sparse derivatives), its lockstep
# closed-loop runner and benchmark. No DDS; the participant is participants/nmpc.

vlrr_add_library(vlrr_nmpc
  SOURCES
    params.cpp
    ocp.cpp
    controller.cpp
    lockstep.cpp
  DEPS vlrr_control vlrr_models vlrr_ldl vlrr_planner vlrr_plan_certifier PkgConfig::IPOPT nlohmann_json::nlohmann_json)

vlrr_add_test(test_nmpc
  SOURCES nmpc_test.cpp kkt_ldl_test.cpp
  DEPS vlrr_nmpc
  TIMEOUT 120)

# Closed-loop lockstep flights of the paper's scenes (a few hundred solves each).
vlrr_add_test(test_nmpc_flight
  SOURCES nmpc_flight_test.cpp
  DEPS vlrr_nmpc
  LABELS slow
  TIMEOUT 600)

vlrr_add_benchmark(nmpc SOURCES nmpc_bench.cpp DEPS vlrr_nmpc)

if(VLRR_TESTS)
  target_compile_definitions(bench-nmpc PRIVATE VLRR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Development tool: fly a scene in lockstep with a preset plus YAML overrides, print JSON.
  add_executable(nmpc-fly fly_main.cpp)
  target_link_libraries(nmpc-fly PRIVATE vlrr_nmpc vlrr_warnings)
endif()
