# tests/cyclone_peer/: an independent DDS peer on Eclipse Cyclone DDS, built from the same
# idl/ files by Cyclone's own idlc (C, no type information, case-sensitive) at build time.
# (CycloneDDS and idlc are found, REQUIRED, by the top-level CMakeLists.txt with the other test packages.)

set(cyc_dir ${CMAKE_BINARY_DIR}/generated_cyclone)
set(cyc_srcs)
foreach(idl ${VLRR_IDL_FILES})
  get_filename_component(rel_dir ${idl} DIRECTORY)
  get_filename_component(base ${idl} NAME_WE)
  set(out ${cyc_dir}/${rel_dir}/${base})
  add_custom_command(
    OUTPUT ${out}.c ${out}.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${cyc_dir}
    COMMAND ${CYCLONE_IDLC} -f case-sensitive -t -Wno-implicit-extensibility -b ${PROJECT_SOURCE_DIR}/idl
            -o ${cyc_dir} -I ${PROJECT_SOURCE_DIR}/idl ${PROJECT_SOURCE_DIR}/idl/${idl}
    DEPENDS ${PROJECT_SOURCE_DIR}/idl/${idl}
    COMMENT "idlc: ${idl}"
    VERBATIM)
  list(APPEND cyc_srcs ${out}.c)
endforeach()
add_library(vlrr_cyclone_types STATIC ${cyc_srcs})
target_include_directories(vlrr_cyclone_types PUBLIC ${cyc_dir})
target_link_libraries(vlrr_cyclone_types PUBLIC CycloneDDS::ddsc)
target_compile_options(vlrr_cyclone_types PRIVATE -w)  # generated code is not ours to lint

# The peer: Cyclone DDS only (no Fast DDS in this program).
add_executable(vlrr_cyclone_peer peer.cpp)
target_link_libraries(vlrr_cyclone_peer PRIVATE vlrr_cyclone_types nlohmann_json::nlohmann_json vlrr_warnings)
set_target_properties(vlrr_cyclone_peer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

set(cyc_defs VLRR_CYCLONE_PEER="$<TARGET_FILE:vlrr_cyclone_peer>"
             VLRR_CYCLONE_CONFIG="${CMAKE_CURRENT_SOURCE_DIR}/loopback.xml")

vlrr_add_test(test_cyclone_interop SOURCES cyclone_interop_test.cpp DEPS vlrr_dds vlrr_test_support
              nlohmann_json::nlohmann_json TIMEOUT 120)
target_compile_definitions(test_cyclone_interop PRIVATE ${cyc_defs})
add_dependencies(test_cyclone_interop vlrr_cyclone_peer)

# By hand: build/tests/vlrr_cyclone_latency [--samples N] [--rate HZ] (Fast DDS -> Cyclone, /vlrr/odom).
add_executable(vlrr_cyclone_latency latency.cpp)
target_include_directories(vlrr_cyclone_latency PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(vlrr_cyclone_latency PRIVATE vlrr_dds nlohmann_json::nlohmann_json CLI11::CLI11 vlrr_warnings)
target_compile_definitions(vlrr_cyclone_latency PRIVATE ${cyc_defs} VLRR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(vlrr_cyclone_latency PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(vlrr_cyclone_latency vlrr_cyclone_peer)
