# Benchmarks: speed is measured here, never asserted in tests. Results: bench/RESULTS.md.
add_executable(tidyup_bench tidyup_bench.cpp)
target_link_libraries(tidyup_bench PRIVATE weave_solver)
