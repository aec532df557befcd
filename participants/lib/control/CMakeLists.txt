# vlrr_control: the controller interface, mission and target sequencing (no DDS).
vlrr_add_library(vlrr_control SOURCES control.cpp DEPS vlrr_scene vlrr_models)
vlrr_add_test(test_control SOURCES control_test.cpp DEPS vlrr_control)
