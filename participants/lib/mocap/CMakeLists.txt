# vlrr_mocap: motion capture without DDS: the Vicon and NatNet wire formats (encode and
# parse, used by the ingest and the simulator), estimator, health, config and the ingest
# pipeline. The participant is participants/mocap_ingest.

# The parsers alone need only Eigen; the fuzzers and the sanitizer test build them again.
set(VLRR_MOCAP_PARSER_SOURCES parse_result.cpp pose.cpp vicon.cpp natnet.cpp)

vlrr_add_library(vlrr_mocap
  SOURCES ${VLRR_MOCAP_PARSER_SOURCES}
          estimator.cpp health.cpp mocap_config.cpp ingest.cpp
  DEPS vlrr_base Eigen3::Eigen)

vlrr_add_test(test_mocap
  SOURCES vicon_test.cpp natnet_test.cpp estimator_test.cpp health_test.cpp
          ingest_test.cpp
  DEPS vlrr_mocap
  LABELS mocap)

if(BUILD_TESTING)
  # The parsers under AddressSanitizer + UndefinedBehaviorSanitizer, over truncated, garbage,
  # bit-flipped and oversized datagrams. Any report aborts the test (no recovery; ASan's
  # defaults include leak checking).
  vlrr_add_test(test_mocap_sanitize
    SOURCES parser_robustness_test.cpp ${VLRR_MOCAP_PARSER_SOURCES}
    DEPS Eigen3::Eigen
    LABELS mocap)
  target_compile_options(test_mocap_sanitize PRIVATE
    -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(test_mocap_sanitize PRIVATE -fsanitize=address,undefined)

  # libFuzzer, one target per parser, seeded with valid packets from the encoders, run for a
  # bounded time; fails on any crash, leak, sanitizer report or timeout. Needs clang++.
  set(VLRR_MOCAP_FUZZ_SECONDS 12 CACHE STRING "Seconds each mocap parser fuzzer runs in ctest")
  add_test(NAME mocap_fuzz
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh
            ${VLRR_CLANGXX} ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/fuzz ${VLRR_MOCAP_FUZZ_SECONDS}
            "$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>")
  # The timeout covers waiting for the machine-wide build lock as well as the 2 runs.
  set_tests_properties(mocap_fuzz PROPERTIES TIMEOUT 1200 LABELS "mocap;fuzz")
endif()
