# vlrr_viz: what rviz2 needs (TF, the flown trail, the photo); no DDS. The participant is
# participants/viz.
vlrr_add_library(vlrr_viz SOURCES viz.cpp DEPS Eigen3::Eigen)
vlrr_add_test(test_viz SOURCES viz_test.cpp DEPS vlrr_viz)
