# Benchmarks (Google Benchmark) and the wavelet-filter rate-distortion study.
find_package(benchmark REQUIRED)

add_executable(bench_model bench_model.cpp)
target_link_libraries(bench_model PRIVATE gv_host benchmark::benchmark)

add_executable(filter_study filter_study.cpp)
target_link_libraries(filter_study PRIVATE gv_host)
