# hls/: the four kernels for high-level synthesis, header-only SystemC in the synthesizable
# subset (README.md). gv_hls is what a testbench or a platform model includes.
add_library(gv_hls INTERFACE)
target_include_directories(gv_hls INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(gv_hls INTERFACE gv_systemc)
