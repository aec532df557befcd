# vlrr_scene: scene files (targets, obstacles, arena, camera) on the world model.
vlrr_add_library(vlrr_scene SOURCES scene.cpp DEPS vlrr_base vlrr_world Eigen3::Eigen)
vlrr_add_test(test_scene SOURCES scene_test.cpp DEPS vlrr_scene)
