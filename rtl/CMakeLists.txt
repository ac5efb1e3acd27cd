# The decoder core under Verilator (rtl/sim): gv_core_sim is the verilated core with its memory
# model and the firmware driving it, used by the core co-simulation and by `gv rtl`.
find_package(verilator REQUIRED HINTS $ENV{VERILATOR_ROOT})
set(GV_CORE_SV gv_reg_pkg.sv gv_core.sv gv_core_regs.sv fifo_sync.sv affine.sv blend.sv patch_mix.sv patch_serial.sv idwt.sv idwt_serial.sv stitch.sv)
list(TRANSFORM GV_CORE_SV PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
set(GV_CORE_SV ${GV_CORE_SV} PARENT_SCOPE)

# Verilator's runtime, compiled once for every verilated target of the build instead of once in
# each (verilate() adds it to every target it is given; there are some twenty).
add_library(gv_verilated STATIC ${VERILATOR_ROOT}/include/verilated.cpp ${VERILATOR_ROOT}/include/verilated_threads.cpp)
target_include_directories(gv_verilated PUBLIC ${VERILATOR_ROOT}/include ${VERILATOR_ROOT}/include/vltstd)
target_compile_definitions(gv_verilated PRIVATE VM_COVERAGE=0 VM_SC=0 VM_TRACE=0 VM_TRACE_FST=0 VM_TRACE_VCD=0)
target_compile_options(gv_verilated PRIVATE -Wno-unused-parameter -Wno-format -Wno-pedantic)
find_package(Threads REQUIRED)
target_link_libraries(gv_verilated PUBLIC Threads::Threads)

# gv_verilate(target verilate-arguments...): verilate() with the runtime taken from gv_verilated.
# No target traces or measures coverage, which is what the runtime's definitions above assume.
function(gv_verilate target)
  verilate(${target} ${ARGN})
  get_target_property(srcs ${target} SOURCES)
  get_target_property(shared gv_verilated SOURCES)
  set(runtime ${srcs})
  list(FILTER runtime INCLUDE REGEX "^${VERILATOR_ROOT}/include/")
  list(FILTER srcs EXCLUDE REGEX "^${VERILATOR_ROOT}/include/")
  if(NOT runtime STREQUAL shared)
    message(FATAL_ERROR "verilate(${target}) wants the runtime ${runtime}; gv_verilated has ${shared}")
  endif()
  set_property(TARGET ${target} PROPERTY SOURCES ${srcs})
  target_link_libraries(${target} PUBLIC gv_verilated)
endfunction()

# The same for models verilated with --sc (SYSTEMC) into SystemC modules: a runtime compiled
# with VM_SC=1, shared by those targets (tests/hls).
add_library(gv_verilated_sc STATIC ${VERILATOR_ROOT}/include/verilated.cpp ${VERILATOR_ROOT}/include/verilated_threads.cpp)
target_include_directories(gv_verilated_sc PUBLIC ${VERILATOR_ROOT}/include ${VERILATOR_ROOT}/include/vltstd)
target_compile_definitions(gv_verilated_sc PRIVATE VM_COVERAGE=0 VM_SC=1 VM_TRACE=0 VM_TRACE_FST=0 VM_TRACE_VCD=0)
target_compile_options(gv_verilated_sc PRIVATE -Wno-unused-parameter -Wno-format -Wno-pedantic)
target_link_libraries(gv_verilated_sc PUBLIC Threads::Threads)
target_compile_definitions(gv_verilated_sc PUBLIC SC_CPLUSPLUS=201703L)  # CMakeLists.txt says why
verilator_link_systemc(gv_verilated_sc)
function(gv_verilate_sc target)
  verilate(${target} SYSTEMC ${ARGN})
  get_target_property(srcs ${target} SOURCES)
  list(FILTER srcs EXCLUDE REGEX "^${VERILATOR_ROOT}/include/")
  set_property(TARGET ${target} PROPERTY SOURCES ${srcs})
  target_link_libraries(${target} PUBLIC gv_verilated_sc)
endfunction()

# The stress streams of the co-simulations (sim/stimulus.cpp): independent of any core.
add_library(gv_stimulus STATIC sim/stimulus.cpp)
target_link_libraries(gv_stimulus PUBLIC gv_host)
target_include_directories(gv_stimulus PUBLIC ${PROJECT_SOURCE_DIR})

# gv_core_sim_config(target [-Gname=value ...]): the core verilated with those parameters.
function(gv_core_sim_config target)
  add_library(${target} STATIC ${CMAKE_CURRENT_SOURCE_DIR}/sim/core_sim.cpp)
  gv_verilate(${target} SOURCES ${GV_CORE_SV} TOP_MODULE gv_core PREFIX Vgv_core INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
           VERILATOR_ARGS -Wall --assert -x-assign unique -x-initial unique ${ARGN})
  target_link_libraries(${target} PUBLIC gv_firmware gv_host gv_stimulus)
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_options(${target} PRIVATE -Wno-unused-parameter -Wno-format -Wno-pedantic)
endfunction()
# The fast configuration (grids up to 257, 256 patches, affine and blend one sample per clock).
gv_core_sim_config(gv_core_sim)
# The low-area configuration of the iCE40 UP5K (docs/hardware.md): grids up to 65, up to 16
# patches, affine and blend serial, two responses queued per read stream (full rate at a read
# latency of 1; the board's is 2, rtl/spram_ctrl.sv), a 16-bit memory port.
set(GV_LOWAREA_PARAMS -GMaxGrid=65 -GPatchBits=4 -GRspDepth=2 "-GSerial=1'b1" -GAddrBits=17 "-GCfgReadable=1'b0" -GBeatBits=16 "-GChanOnly=1'b1")
set(GV_LOWAREA_PARAMS ${GV_LOWAREA_PARAMS} PARENT_SCOPE)
gv_core_sim_config(gv_core_sim_lowarea ${GV_LOWAREA_PARAMS})
