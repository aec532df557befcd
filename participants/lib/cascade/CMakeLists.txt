# cascade: the built-in stabilising controller, shared by the autopilot baseline and the
# safety monitor's fallback: the PX4-style cascade, the mixer, jerk-limited straight legs,
# flight modes (the pilot). No DDS. (Namespace vlrr::autopilot, where it was born.)
vlrr_add_library(vlrr_cascade
  SOURCES mixer.cpp cascade.cpp trajectory.cpp track.cpp pilot.cpp
  DEPS vlrr_control vlrr_models)

vlrr_add_test(test_cascade
  SOURCES mixer_test.cpp cascade_test.cpp trajectory_test.cpp track_test.cpp
  DEPS vlrr_cascade)
