# Libraries shared by participants and the CLI (no DDS in here).
add_subdirectory(ldl)      # the sparse LDLᵀ behind Ipopt's KKT solves (NMPC and planner)
add_subdirectory(cascade)  # the PX4-style cascade and pilot (autopilot and the monitor's fallback)
add_subdirectory(planner)
add_subdirectory(safety)   # the safety monitor's rules (the monitor, vlrr plan --certify, the NMPC's fast preset)
