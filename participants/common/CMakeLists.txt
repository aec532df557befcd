# vlrr_core: config, clock, logging, shutdown, topic registry, IDL schema; no DDS.
vlrr_add_library(vlrr_core
  SOURCES config.cpp clock.cpp log.cpp shutdown.cpp topics.cpp idl_schema.cpp scene.cpp udp.cpp process.cpp memory.cpp
  DEPS vlrr_idl_text vlrr_world yaml-cpp spdlog::spdlog nlohmann_json::nlohmann_json Eigen3::Eigen Threads::Threads)

# vlrr_dds: the participant runtime on Fast DDS (entities by profile, typed and raw types).
vlrr_add_library(vlrr_dds
  SOURCES dds.cpp raw_type.cpp node.cpp ros_graph.cpp security.cpp
  DEPS vlrr_core vlrr_types vlrr_keystore fastrtps fastcdr CLI11::CLI11)
target_compile_definitions(vlrr_dds PRIVATE VLRR_SOURCE_QOS_DIR="${PROJECT_SOURCE_DIR}/qos")

vlrr_add_test(test_config SOURCES config_test.cpp DEPS vlrr_core)
vlrr_add_test(test_core SOURCES topics_test.cpp idl_schema_test.cpp shutdown_test.cpp clock_test.cpp memory_test.cpp DEPS vlrr_core)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/scene_test.cpp)
  vlrr_add_test(test_scene SOURCES scene_test.cpp DEPS vlrr_core)
endif()

# vlrr_control: the controller interface, mission and target sequencing (no DDS).
if(NOT "models" IN_LIST VLRR_EXCLUDE)
  vlrr_add_library(vlrr_control SOURCES control.cpp DEPS vlrr_core vlrr_models)
  vlrr_add_test(test_control SOURCES control_test.cpp DEPS vlrr_control)
  # vlrr_convert: IDL types <-> domain types, for the nodes.
  vlrr_add_library(vlrr_convert SOURCES convert.cpp DEPS vlrr_dds vlrr_control)
  vlrr_add_test(test_convert SOURCES convert_test.cpp DEPS vlrr_convert)
  # The DDS node of every controller participant.
  vlrr_add_library(vlrr_controller_node SOURCES controller_node.cpp DEPS vlrr_convert)
endif()
