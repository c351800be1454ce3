revisit_add_gtest(test_plan SOURCES test_node_tree.cpp test_node_grid.cpp
                  test_map_edge_checker.cpp test_checker_block_source.cpp test_checker_columns.cpp
                  test_rrt_star.cpp)
