# vlrr_msgs as a ROS 2 interface package: `colcon build` in a workspace that holds (or links)
# this folder, then `source install/setup.bash`, and `ros2 topic echo /vlrr/safety/status`
# shows the stack's topics.
#
# The .msg files are not in the repository: they are generated from the stack's idl/ at
# configure time by the stack's own CLI (`vlrr msgs export`, participants/lib/base/ros_msg.hpp),
# so there is no second hand-written copy to drift. Build the stack first (the README's main
# command), or point -DVLRR_CLI at a `vlrr` binary.
cmake_minimum_required(VERSION 3.8)
project(vlrr_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(sensor_msgs REQUIRED)
find_package(std_msgs REQUIRED)

set(VLRR_CLI "" CACHE FILEPATH "the vlrr CLI (default: the stack's build/bin/vlrr, then vlrr on PATH)")
if(NOT VLRR_CLI)
  find_program(VLRR_CLI_FOUND vlrr HINTS ${CMAKE_CURRENT_SOURCE_DIR}/../../build/bin)
  if(NOT VLRR_CLI_FOUND)
    message(FATAL_ERROR "vlrr_msgs: the vlrr CLI is needed to generate the .msg files from idl/; build the stack "
                        "first or give -DVLRR_CLI=/path/to/vlrr")
  endif()
  set(VLRR_CLI ${VLRR_CLI_FOUND})
endif()

set(gen ${CMAKE_CURRENT_BINARY_DIR}/from_idl)
execute_process(COMMAND ${VLRR_CLI} msgs export --out ${gen} --package vlrr_msgs
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "vlrr_msgs: `${VLRR_CLI} msgs export` failed: ${err}")
endif()
file(GLOB msg_files RELATIVE ${gen} ${gen}/msg/*.msg)
set(interfaces "")
foreach(f ${msg_files})
  list(APPEND interfaces "${gen}:${f}")  # rosidl's base:relative form for generated files
endforeach()

rosidl_generate_interfaces(${PROJECT_NAME} ${interfaces}
  DEPENDENCIES builtin_interfaces geometry_msgs sensor_msgs std_msgs)
ament_export_dependencies(rosidl_default_runtime)
ament_package()
