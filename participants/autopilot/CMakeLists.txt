# The participant vlrr-autopilot (same topics as vlrr-nmpc): main and node; its library is
# participants/lib/autopilot.
vlrr_add_participant(autopilot SOURCES main.cpp DEPS vlrr_autopilot vlrr_controller_node vlrr_dds)
