# vlrr_base: typed configuration, clock, logging, shutdown, child processes, UDP sockets,
# memory locking, the topic registry and the IDL schema reader. The lowest layer: no Eigen,
# no DDS, and nothing of the project but itself (tests/layering_test.cpp).
vlrr_add_library(vlrr_base
  SOURCES config.cpp clock.cpp log.cpp shutdown.cpp topics.cpp idl_schema.cpp ros_msg.cpp udp.cpp process.cpp memory.cpp
  DEPS vlrr_idl_text yaml-cpp spdlog::spdlog Threads::Threads)

vlrr_add_test(test_config SOURCES config_test.cpp DEPS vlrr_base)
vlrr_add_test(test_core SOURCES topics_test.cpp idl_schema_test.cpp ros_msg_test.cpp shutdown_test.cpp clock_test.cpp memory_test.cpp process_test.cpp DEPS vlrr_base)
