# The participant vlrr-nmpc: main and node; its library is participants/lib/nmpc.
vlrr_add_participant(nmpc SOURCES main.cpp DEPS vlrr_nmpc vlrr_controller_node vlrr_dds)
