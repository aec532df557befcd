# vlrr_foxglove: the Foxglove WebSocket protocol (foxglove.websocket.v1) and a server for it on
# websocketpp over standalone Asio (both header-only Debian packages: libwebsocketpp-dev,
# libasio-dev), without DDS. The participant vlrr-foxglove-bridge feeds it from the bus.
vlrr_add_library(vlrr_foxglove SOURCES protocol.cpp server.cpp client.cpp DEPS nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(vlrr_foxglove PUBLIC ASIO_STANDALONE)

vlrr_add_test(test_foxglove SOURCES foxglove_test.cpp DEPS vlrr_foxglove)
