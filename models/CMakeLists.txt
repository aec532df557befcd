# models/: the paper's quadrotor (parameters, 13-state dynamics, RK4 with exact first and
# second derivatives, CVODE integration, RK4-vs-CVODE validation, the simulator's plant).
# No DDS in here. The AutoDiff instantiation lives alone in autodiff.cpp (slow to compile).

vlrr_add_library(vlrr_models
  SOURCES
    params.cpp
    quadrotor.cpp
    autodiff.cpp
    cvode.cpp
    validate.cpp
    plant.cpp
  DEPS
    vlrr_base
    vlrr_world
    Eigen3::Eigen
    SUNDIALS::cvode_shared
    SUNDIALS::nvecserial_shared
    nlohmann_json::nlohmann_json)

vlrr_add_test(test_models
  SOURCES
    quadrotor_test.cpp
    cvode_test.cpp
    plant_test.cpp
    params_test.cpp
  DEPS vlrr_models)
if(TARGET test_models)
  target_compile_definitions(test_models PRIVATE VLRR_MODELS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endif()

vlrr_add_benchmark(models SOURCES models_bench.cpp DEPS vlrr_models)
