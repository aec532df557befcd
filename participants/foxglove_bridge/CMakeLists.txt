# The participant vlrr-foxglove-bridge: main and node; its library is participants/lib/foxglove.
vlrr_add_participant(foxglove-bridge SOURCES main.cpp node.cpp DEPS vlrr_foxglove vlrr_bag_node vlrr_dds)
