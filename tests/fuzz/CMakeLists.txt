# Fuzz targets (tests/fuzz/README.md). With GV_FUZZ=ON (clang) each links libFuzzer and CTest runs
# it for GV_FUZZ_RUNS executions over its seed corpus, regression inputs and dictionary (label
# fuzz); otherwise replay_main.cpp replays the seeds and regression inputs (label robustness).
set(GV_FUZZ_TARGETS packet sequence_header stream firmware obj ply gltf layer)
set(GV_FUZZ_RUNS 3000 CACHE STRING "libFuzzer executions per target in the test suite")
add_library(gv_fuzz_common STATIC fuzz_common.cpp)
target_link_libraries(gv_fuzz_common PUBLIC gv_host gv_firmware)
target_include_directories(gv_fuzz_common PUBLIC ${PROJECT_SOURCE_DIR})
set(dir ${CMAKE_CURRENT_SOURCE_DIR})
foreach(t ${GV_FUZZ_TARGETS})
  set(dict ${dir}/gv.dict)
  if(t STREQUAL "obj" OR t STREQUAL "ply" OR t STREQUAL "gltf")
    add_executable(fuzz_${t} fuzz_mesh.cpp)  # one source, the mesh format by extension
    target_compile_definitions(fuzz_${t} PRIVATE GV_FUZZ_EXT=".${t}")
    set(dict ${dir}/${t}.dict)
  else()
    add_executable(fuzz_${t} fuzz_${t}.cpp)
  endif()
  target_link_libraries(fuzz_${t} PRIVATE gv_fuzz_common)
  set(inputs ${dir}/corpus/${t})
  if(EXISTS ${dir}/regressions/${t})
    list(APPEND inputs ${dir}/regressions/${t})
  endif()
  if(GV_FUZZ)
    target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus/${t})  # what libFuzzer finds is written here
    file(MAKE_DIRECTORY ${work} ${CMAKE_CURRENT_BINARY_DIR}/findings)
    add_test(NAME fuzz_${t} COMMAND fuzz_${t} -runs=${GV_FUZZ_RUNS} -seed=1 -max_len=16384 -timeout=30
             -rss_limit_mb=2048 -dict=${dict} -print_final_stats=1
             -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/findings/${t}- ${work} ${inputs})
    set_tests_properties(fuzz_${t} PROPERTIES LABELS fuzz)
  else()
    target_sources(fuzz_${t} PRIVATE replay_main.cpp)
    add_test(NAME fuzz_${t}_replay COMMAND fuzz_${t} ${inputs})
    set_tests_properties(fuzz_${t}_replay PROPERTIES LABELS robustness)
  endif()
endforeach()
