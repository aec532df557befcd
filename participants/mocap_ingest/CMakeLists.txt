# The participant vlrr-mocap-ingest: main and node (socket + DDS around the library); its
# library is participants/lib/mocap.
vlrr_add_participant(mocap-ingest SOURCES main.cpp node.cpp DEPS vlrr_mocap vlrr_convert vlrr_dds)
