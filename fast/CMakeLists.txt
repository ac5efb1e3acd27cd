# The fast kernels (fast/kernels.hpp): fast/isa.cpp built once per instruction set, each build in
# its own namespace, and the tables that pick among them at run time and thread them with TBB.
find_package(TBB REQUIRED)

add_library(gv_fast_generic OBJECT isa.cpp)
target_compile_definitions(gv_fast_generic PRIVATE GV_FAST_ISA=generic)
set(gv_fast_isas gv_fast_generic)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_library(gv_fast_avx512 OBJECT isa.cpp)
  target_compile_definitions(gv_fast_avx512 PRIVATE GV_FAST_ISA=avx512 GV_FAST_HAVE_AVX512=1)
  # -Wno-maybe-uninitialized: GCC 12 warns inside its own AVX-512 headers (_mm512_undefined_*).
  target_compile_options(gv_fast_avx512 PRIVATE -march=x86-64-v4 -mtune=generic $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  list(APPEND gv_fast_isas gv_fast_avx512)
  set(gv_fast_have_avx512 1)
endif()
foreach(t ${gv_fast_isas})
  target_link_libraries(${t} PRIVATE gv_model)
  target_compile_options(${t} PRIVATE -O3)
endforeach()

add_library(gv_fast STATIC kernels.cpp)
foreach(t ${gv_fast_isas})
  target_sources(gv_fast PRIVATE $<TARGET_OBJECTS:${t}>)
endforeach()
if(gv_fast_have_avx512)
  target_compile_definitions(gv_fast PUBLIC GV_FAST_HAVE_AVX512=1)
  target_compile_definitions(gv_fast_avx512 PRIVATE GV_FAST_HAVE_AVX512=1)
endif()
target_link_libraries(gv_fast PUBLIC gv_model TBB::tbb)
# Linked into libgv's shared library (lib/), so position-independent, as the other libraries are.
set_target_properties(gv_fast ${gv_fast_isas} PROPERTIES POSITION_INDEPENDENT_CODE ON)
