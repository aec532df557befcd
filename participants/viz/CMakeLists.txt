# The participant vlrr-viz: main and node; its library is participants/lib/viz.
vlrr_add_participant(viz SOURCES main.cpp node.cpp DEPS vlrr_viz vlrr_convert vlrr_dds)
