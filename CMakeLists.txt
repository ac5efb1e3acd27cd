# gv: geometry-video codec with a hardware decoder. One build for the model, host tools, tests
# and benchmarks (and, as they land, RTL co-simulation, HLS and firmware).
cmake_minimum_required(VERSION 3.25)
project(gv VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GV_BUILD_TESTS "Build the GoogleTest suites" ON)
option(GV_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(GV_BUILD_RTL "Build the decoder core under Verilator (gv rtl, core co-simulation)" ON)

option(GV_WEB "Build the web player: the model in WebAssembly with emscripten (web/, tests labelled web)" ON)
option(GV_QEMU "Cross-build the firmware for RV32 and run it under QEMU (tests labelled qemu)" ON)
option(GV_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GV_FUZZ "Build the fuzz targets with libFuzzer (clang; implies GV_SANITIZE)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(GV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GV_FUZZ needs clang (configure with CC=clang CXX=clang++)")
  endif()
  set(GV_SANITIZE ON)
endif()
if(GV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# Python (the module in python/, scripts, tests) is Debian's, where python3-numpy and pybind11-dev
# are installed, not an interpreter that comes earlier on PATH.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter")
endif()

# SystemC (Debian's libsystemc-dev, with TLM-2.0): the simulator of the HLS kernels (hls/) and of
# the platform model (platform/).
find_path(GV_SYSTEMC_INCLUDE systemc.h)
find_library(GV_SYSTEMC_LIBRARY systemc)
if(NOT GV_SYSTEMC_INCLUDE OR NOT GV_SYSTEMC_LIBRARY)
  message(FATAL_ERROR "SystemC not found: scripts/setup.sh installs Debian's libsystemc-dev")
endif()
add_library(gv_systemc INTERFACE)
target_include_directories(gv_systemc SYSTEM INTERFACE ${GV_SYSTEMC_INCLUDE})
target_link_libraries(gv_systemc INTERFACE ${GV_SYSTEMC_LIBRARY})
# Debian builds libsystemc for C++17 and its headers check the standard a user compiles with
# (sc_api_version_2_3_4_cxx201703L): code including them here is compiled as C++20 with the
# library's API level stated.
target_compile_definitions(gv_systemc INTERFACE SC_CPLUSPLUS=201703L)

add_subdirectory(model)
add_subdirectory(fast)
add_subdirectory(firmware)
add_subdirectory(host)
add_subdirectory(lib)
add_subdirectory(platform)
add_subdirectory(web)
if(NOT GV_SANITIZE)  # a sanitized module cannot load into an unsanitized interpreter
  add_subdirectory(python)
endif()
if(GV_BUILD_RTL)
  add_subdirectory(rtl)
  add_subdirectory(hls)
endif()

if(GV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GV_FUZZ)
  # Coverage for libFuzzer in the code the fuzz targets reach (not the Verilated models); the
  # targets themselves link the runtime (tests/fuzz).
  foreach(t gv_model gv_model_enc gv_host gv_firmware gv_fuzz_common)
    target_compile_options(${t} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
  # The kernels are straight-line arithmetic over bounds the parsers checked: comparison tracing
  # there costs a factor of ten in executions and finds nothing the parsers' coverage misses.
  # They keep ASan and UBSan.
  set_source_files_properties(model/idwt.cpp model/affine.cpp model/blend.cpp model/stitch.cpp model/weights.cpp
                              DIRECTORY model TARGET_DIRECTORY gv_model PROPERTIES COMPILE_OPTIONS -fno-sanitize=fuzzer-no-link)
endif()
if(GV_BUILD_BENCH)
  add_subdirectory(bench)
endif()
