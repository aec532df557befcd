# VLRR stack: a Fast DDS data-centric drone middleware stack for the UAV-VLRR system.
cmake_minimum_required(VERSION 3.22)
project(vlrr VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
# RelWithDebInfo with line tables only (-g1): backtraces and profilers still name file and
# line, and the build is a third faster than with full -g (measured: 23.7 -> 17.5 s for
# one participant); code generation is the same. -DCMAKE_BUILD_TYPE=Debug for variables.
set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG")
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# The main job (the README's first command) builds the participants and the vlrr CLI,
# nothing else, and needs no test-only package. VLRR_TESTS=ON (the README's test command)
# builds every test, benchmark and development tool, and configure stops when any package
# a test needs is missing: nothing is left out silently, in either mode.
option(VLRR_TESTS "Build and register every test and benchmark (fails when a test dependency is missing)" OFF)
set(BUILD_TESTING ${VLRR_TESTS} CACHE BOOL "Follows VLRR_TESTS" FORCE)
set(VLRR_BUILD_BENCHMARKS ${VLRR_TESTS})
include(CTest)

# --- dependencies, all from Debian 12 packages (docker/install-deps.sh) ---
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(SUNDIALS 6 REQUIRED COMPONENTS cvode nvecserial)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(ZLIB REQUIRED)                                # CRC-32 of MCAP bags (participants/lib/bag)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)   # MCAP chunk compression
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(CURL REQUIRED)  # the HTTP transport of the LLM/VLM clients (participants/perception)
find_package(tinyxml2 REQUIRED)  # QoS profile files (vlrr qos check, deploy profile)
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)  # DDS-Security keystores (participants/lib/security)
find_package(Threads REQUIRED)
if(VLRR_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  find_package(benchmark REQUIRED)
  find_package(CycloneDDS REQUIRED)                               # tests/cyclone_peer
  find_program(CYCLONE_IDLC idlc REQUIRED)
  pkg_check_modules(NFQ REQUIRED IMPORTED_TARGET libnetfilter_queue)  # tests/support/netdelay.cpp
  find_program(VLRR_CLANGXX NAMES clang++ clang++-14 REQUIRED)    # the mocap parsers' libFuzzer
  # programs the tests run (network namespaces, packet filters, capture, keys)
  foreach(tool ip nft iptables ping tshark openssl)
    find_program(VLRR_TOOL_${tool} ${tool} REQUIRED)
  endforeach()
  # ROS 2's interface tooling as Debian ships it (tests/rosidl: vlrr_msgs built by rosidl)
  # (checked by file: loading them here would pull ament's CMake machinery into this project)
  foreach(cfg share/ament_cmake/cmake/ament_cmakeConfig.cmake share/rosidl_cmake/cmake/rosidl_cmakeConfig.cmake
              share/rosidl_generator_cpp/cmake/rosidl_generator_cppConfig.cmake
              share/rosidl_runtime_cpp/cmake/rosidl_runtime_cppConfig.cmake
              lib/x86_64-linux-gnu/cmake/rosidl_typesupport_introspection_cpp/rosidl_typesupport_introspection_cppConfig.cmake)
    if(NOT EXISTS /usr/${cfg})
      message(FATAL_ERROR "VLRR_TESTS: /usr/${cfg} is missing (docker/install-deps.sh --test installs it)")
    endif()
  endforeach()
  # npm clients that judge our output need node and npm, whichever package brought them
  find_program(VLRR_NODE node REQUIRED)
  find_program(VLRR_NPM npm REQUIRED)
endif()
find_program(FASTDDSGEN fastddsgen REQUIRED)

include(cmake/vlrr.cmake)

# For development only: folders to leave out of this build tree (e.g. "models;perception").
set(VLRR_EXCLUDE "" CACHE STRING "Folders (models, or a participant name) to leave out of the build")

add_subdirectory(idl)
add_subdirectory(models/world)  # the world model: below models and the scene loader
if(NOT "models" IN_LIST VLRR_EXCLUDE)
  add_subdirectory(models)
endif()
add_subdirectory(participants)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
