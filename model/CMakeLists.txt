# The reference model. gv_model is the decoder: freestanding-safe, so it is compiled without
# exceptions or RTTI (a use of either is a build error). gv_model_enc is the encoder half.
add_library(gv_model STATIC
  bits.cpp entropy.cpp idwt.cpp syntax.cpp weights.cpp affine.cpp blend.cpp stitch.cpp kernels.cpp decoder.cpp output.cpp)
target_include_directories(gv_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_options(gv_model PRIVATE -fno-exceptions -fno-rtti)

add_library(gv_model_enc STATIC entropy_enc.cpp syntax_enc.cpp)
target_link_libraries(gv_model_enc PUBLIC gv_model)

# The firmware compiles the decoder freestanding. This object library builds the same sources
# with -ffreestanding; tests/freestanding_check.cmake verifies that they reference no symbol
# beyond memcpy/memset/memmove (no allocation, no exceptions, no C++ runtime).
add_library(gv_model_freestanding OBJECT
  bits.cpp entropy.cpp idwt.cpp syntax.cpp weights.cpp affine.cpp blend.cpp stitch.cpp kernels.cpp decoder.cpp output.cpp)
target_include_directories(gv_model_freestanding PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_options(gv_model_freestanding PRIVATE -ffreestanding -fno-exceptions -fno-rtti
  -fno-threadsafe-statics -fno-asynchronous-unwind-tables -Os)
if(GV_SANITIZE)  # the freestanding check counts every external symbol: no sanitizer runtime here
  target_compile_options(gv_model_freestanding PRIVATE -fno-sanitize=all)
endif()

# The original-connectivity layer (docs/bitstream.md §17): its faces come through Draco's
# edgebreaker (Debian's libdraco-dev), so it is a library of its own, outside the freestanding set
# and the WebAssembly build (web/), which decodes geometry images only.
if(NOT EMSCRIPTEN)
  find_package(draco REQUIRED CONFIG)
  add_library(gv_model_vertex STATIC vertex.cpp vertex_enc.cpp)
  target_link_libraries(gv_model_vertex PUBLIC gv_model_enc draco::draco)
endif()
