# vlrr_bag: rosbag2-compatible bags (sqlite3 or MCAP storage, metadata.yaml) without DDS: the
# writer and reader, the MCAP file format, the offered-QoS YAML, and the cores of `vlrr bag record` (queue and
# writer thread) and `vlrr bag play` (timing). The DDS side lives in participants/cli/bag_cmd.cpp.
vlrr_add_library(vlrr_bag
  SOURCES sqlite.cpp mcap.cpp qos_yaml.cpp metadata.cpp writer.cpp reader.cpp recorder.cpp player.cpp
  DEPS SQLite::SQLite3 ZLIB::ZLIB PkgConfig::ZSTD PkgConfig::LZ4 yaml-cpp Threads::Threads)

vlrr_add_test(test_bag SOURCES bag_test.cpp DEPS vlrr_bag vlrr_base)
if(VLRR_TESTS)
  target_compile_definitions(test_bag PRIVATE VLRR_ROS2_BAGS_DIR="${PROJECT_SOURCE_DIR}/../shared/interop/ros2-bags")
endif()
