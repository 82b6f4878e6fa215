find_package(benchmark REQUIRED)
add_executable(celldry_bench bench_step.cpp)
target_compile_options(celldry_bench PRIVATE ${CELLDRY_WARNINGS})
target_link_libraries(celldry_bench PRIVATE celldry_lib benchmark::benchmark)
