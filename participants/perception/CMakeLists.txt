# Perception: sentence + top-down photo -> targets and obstacles in metres.
# core/ is the DDS-free library (camera, renderer, detector, command, VLM/LLM clients, eval).

vlrr_add_library(vlrr_perception
  SOURCES
    core/camera.cpp
    core/colors.cpp
    core/command.cpp
    core/detect.cpp
    core/eval.cpp
    core/http_curl.cpp
    core/llm.cpp
    core/render.cpp
    core/vlm.cpp
  DEPS vlrr_core ${OpenCV_LIBS} nlohmann_json::nlohmann_json Eigen3::Eigen)
target_compile_definitions(vlrr_perception PRIVATE VLRR_HAVE_CURL=1)  # the HTTP transport of the LLM/VLM clients
target_link_libraries(vlrr_perception PRIVATE CURL::libcurl)

vlrr_add_test(test_perception
  SOURCES
    core/camera_test.cpp
    core/command_test.cpp
    core/detect_test.cpp
    core/eval_test.cpp
    core/llm_test.cpp
    core/render_test.cpp
    core/vlm_test.cpp
  DEPS vlrr_perception)

# The participant.
vlrr_add_participant(perception SOURCES main.cpp node.cpp DEPS vlrr_perception vlrr_convert vlrr_dds)
