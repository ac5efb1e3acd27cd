# hls/: the four kernels for high-level synthesis, header-only SystemC in the synthesizable
# subset (README.md). gv_hls is what a testbench or a platform model includes.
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

add_library(gv_hls INTERFACE)
target_include_directories(gv_hls INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(gv_hls INTERFACE gv_systemc)
