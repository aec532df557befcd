# The participant vlrr-safety-monitor: main and node; its library is participants/lib/monitor.
vlrr_add_participant(safety-monitor SOURCES main.cpp node.cpp DEPS vlrr_safety vlrr_convert vlrr_dds)
