# Benchmarks: speed is measured here, never asserted in tests. Results: bench/RESULTS.md.
add_executable(tidyup_bench tidyup_bench.cpp)
target_link_libraries(tidyup_bench PRIVATE weave_solver)
# Reachability queries: exact free space (CGAL) against OMPL on the same motions.
add_executable(free_space_bench free_space_bench.cpp)
target_link_libraries(free_space_bench PRIVATE weave_placement_graph weave_problem)
# Smoothing (Ipopt) and timing of plan motions.
add_executable(smoothing_bench smoothing_bench.cpp smoothing_panda.cpp)
target_link_libraries(smoothing_bench PRIVATE weave_solver)
target_compile_definitions(smoothing_bench PRIVATE WEAVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The Panda table-top benchmark: Sussman, blocks 4-8, Hanoi 3-5, problem 2 (issue 6).
add_executable(arm_bench arm_bench.cpp)
target_link_libraries(arm_bench PRIVATE weave_solver)
target_compile_definitions(arm_bench PRIVATE WEAVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Several robots: forklift problems 1 and 2, two-robot tidy-up; parallel schedule (issue 4).
add_executable(multi_robot_bench multi_robot_bench.cpp)
target_link_libraries(multi_robot_bench PRIVATE weave_solver)
target_compile_definitions(multi_robot_bench PRIVATE WEAVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
