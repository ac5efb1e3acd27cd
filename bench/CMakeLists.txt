# Benchmarks (Google Benchmark) and the wavelet-filter rate-distortion study.
find_package(benchmark REQUIRED)
find_package(CLI11 2 REQUIRED)

add_executable(bench_model bench_model.cpp)
target_link_libraries(bench_model PRIVATE gv_host gv_fast benchmark::benchmark)

# Prepare per stage and encode per predictor, on 1 thread and on all.
add_executable(bench_pipeline bench_pipeline.cpp)
target_link_libraries(bench_pipeline PRIVATE gv_host gv_fast CLI11::CLI11)

add_executable(filter_study filter_study.cpp)
target_link_libraries(filter_study PRIVATE gv_host)

add_executable(repeat_stream repeat_stream.cpp)
target_link_libraries(repeat_stream PRIVATE gv_host)
add_executable(hostile_stream hostile_stream.cpp)
target_link_libraries(hostile_stream PRIVATE gv_host)
# The web player's decoder built natively: the baseline of scripts/web_bench.sh.
add_executable(web_bench web_bench.cpp)
target_link_libraries(web_bench PRIVATE gv_host gv_web_decoder)

# The timed model of the core (firmware/core_timing.hpp) calibrated against the verilated core,
# fast and low-area: the costs it prints go into firmware/core_timing.cpp. A tool, built once
# (not in the sanitizer build).
if(GV_BUILD_RTL AND NOT GV_SANITIZE)
  add_executable(core_timing_fit core_timing_fit.cpp)
  target_link_libraries(core_timing_fit PRIVATE gv_core_sim)
  add_executable(core_timing_fit_lowarea core_timing_fit.cpp)
  target_link_libraries(core_timing_fit_lowarea PRIVATE gv_core_sim_lowarea)
  target_compile_definitions(core_timing_fit_lowarea PRIVATE GV_LOWAREA=1)
  foreach(t core_timing_fit core_timing_fit_lowarea)
    target_compile_definitions(${t} PRIVATE GV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR})
  endforeach()
endif()

# Keeps the benchmark programs working: one very short run of each (not a timing test).
add_test(NAME bench_smoke COMMAND bench_model --benchmark_min_time=0.001 --benchmark_filter=/65)
add_test(NAME filter_study_smoke COMMAND filter_study --size 33)
add_test(NAME web_bench_smoke COMMAND web_bench ${PROJECT_SOURCE_DIR}/tests/vectors/gop_ball65_global_dd137.gv --repeat 1)
add_test(NAME bench_pipeline_smoke COMMAND ${CMAKE_COMMAND} -DGV=$<TARGET_FILE:gv> -DBENCH=$<TARGET_FILE:bench_pipeline>
         -DWORK=${CMAKE_CURRENT_BINARY_DIR}/pipeline_smoke -P ${CMAKE_CURRENT_SOURCE_DIR}/bench_pipeline_smoke.cmake)
set_tests_properties(bench_smoke filter_study_smoke web_bench_smoke bench_pipeline_smoke PROPERTIES LABELS bench)
