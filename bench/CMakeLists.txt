# Benchmarks (Google Benchmark) and the wavelet-filter rate-distortion study.
find_package(benchmark REQUIRED)

add_executable(bench_model bench_model.cpp)
target_link_libraries(bench_model PRIVATE gv_host benchmark::benchmark)

add_executable(filter_study filter_study.cpp)
target_link_libraries(filter_study PRIVATE gv_host)

add_executable(repeat_stream repeat_stream.cpp)
target_link_libraries(repeat_stream PRIVATE gv_host)
add_executable(hostile_stream hostile_stream.cpp)
target_link_libraries(hostile_stream PRIVATE gv_host)
# The web player's decoder built natively: the baseline of scripts/web_bench.sh.
add_executable(web_bench web_bench.cpp)
target_link_libraries(web_bench PRIVATE gv_host gv_web_decoder)

# Keeps the benchmark programs working: one very short run of each (not a timing test).
add_test(NAME bench_smoke COMMAND bench_model --benchmark_min_time=0.001 --benchmark_filter=/65)
add_test(NAME filter_study_smoke COMMAND filter_study --size 33)
add_test(NAME web_bench_smoke COMMAND web_bench ${PROJECT_SOURCE_DIR}/tests/vectors/gop_ball65_global_dd137.gv --repeat 1)
set_tests_properties(bench_smoke filter_study_smoke web_bench_smoke PROPERTIES LABELS bench)
