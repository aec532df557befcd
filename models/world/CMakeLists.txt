# models/world/: the world model, defined once (obstacles, arena box, keep-out radius,
# clearance); Eigen only, below every other library (models, scene loader, monitor, OCP).
vlrr_add_library(vlrr_world SOURCES world.cpp DEPS Eigen3::Eigen)
vlrr_add_test(test_world SOURCES world_test.cpp DEPS vlrr_world)
