# Build helpers shared by every folder: one warnings target and four add-functions.

add_library(vlrr_warnings INTERFACE)
target_compile_options(vlrr_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual
  -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)

# Every target sees the project root (includes read "models/quadrotor.hpp") and the
# generated type headers (includes read "nav_msgs/msg/Odometry.h").
function(_vlrr_common target)
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
  target_link_libraries(${target} PRIVATE vlrr_warnings)
endfunction()

# vlrr_add_library(NAME SOURCES a.cpp ... DEPS lib ...)
function(vlrr_add_library name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${A_SOURCES})
  _vlrr_common(${name})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(${name} PUBLIC ${A_DEPS})
endfunction()

# vlrr_add_participant(NAME SOURCES main.cpp ... DEPS lib ...) -> build/bin/vlrr-NAME
function(vlrr_add_participant name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(vlrr-${name} ${A_SOURCES})
  _vlrr_common(vlrr-${name})
  # main.cpp and node.cpp in one translation unit: the Fast DDS, CLI11 and generated-type
  # headers are parsed once per participant instead of twice (time to first flight).
  set_target_properties(vlrr-${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  target_link_libraries(vlrr-${name} PRIVATE ${A_DEPS})
endfunction()

# vlrr_add_test(NAME SOURCES t.cpp ... DEPS lib ... [LABELS l ...] [ENV K=V] [TIMEOUT s] [SERIAL])
# A GoogleTest program in build/tests; its cases are discovered when ctest runs.
function(vlrr_add_test name)
  if(NOT BUILD_TESTING)
    return()
  endif()
  cmake_parse_arguments(A "SERIAL" "TIMEOUT" "SOURCES;DEPS;LABELS;ENV" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  _vlrr_common(${name})
  target_link_libraries(${name} PRIVATE ${A_DEPS} GTest::gtest GTest::gtest_main Threads::Threads)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 120)
  endif()
  # Where the sources and programs are: compiled in (tests/support/process.hpp).
  target_compile_definitions(${name} PRIVATE VLRR_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             VLRR_TEST_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  set(props TIMEOUT ${A_TIMEOUT})
  # CMake 3.25's gtest_discover_tests splits list-valued properties: one variable only.
  if(A_ENV)
    list(LENGTH A_ENV n_env)
    if(n_env GREATER 1)
      message(FATAL_ERROR "vlrr_add_test(${name}): give at most one ENV variable")
    endif()
    list(APPEND props ENVIRONMENT "${A_ENV}")
  endif()
  # SERIAL: real-time multi-process tests that must not share the 2 cores with others.
  if(A_SERIAL)
    list(APPEND props RUN_SERIAL TRUE)
  endif()
  if(A_LABELS)
    list(APPEND props LABELS "${A_LABELS}")
  endif()
  gtest_discover_tests(${name}
    DISCOVERY_MODE PRE_TEST
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
    PROPERTIES ${props})
endfunction()

# vlrr_add_benchmark(NAME SOURCES b.cpp ... DEPS lib ...) -> build/bin/bench-NAME
function(vlrr_add_benchmark name)
  if(NOT VLRR_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(bench-${name} ${A_SOURCES})
  _vlrr_common(bench-${name})
  target_link_libraries(bench-${name} PRIVATE ${A_DEPS} benchmark::benchmark benchmark::benchmark_main)
endfunction()
