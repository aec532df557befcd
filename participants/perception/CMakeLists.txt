# The participant vlrr-perception: main and node; its library is participants/lib/perception.
vlrr_add_participant(perception SOURCES main.cpp node.cpp DEPS vlrr_perception vlrr_convert vlrr_dds)
