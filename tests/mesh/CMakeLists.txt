vehaero_add_test(test_mesh_dual SOURCES test_dual_geometry.cpp test_gradient.cpp test_quality.cpp test_box.cpp test_renumber.cpp)
