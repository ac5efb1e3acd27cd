# The decoder core under Verilator (rtl/sim): gv_core_sim is the verilated core with its memory
# model and the firmware driving it, used by the core co-simulation and by `gv rtl`.
find_package(verilator REQUIRED HINTS $ENV{VERILATOR_ROOT})
set(GV_CORE_SV gv_reg_pkg.sv gv_core.sv gv_core_regs.sv fifo_sync.sv affine.sv blend.sv patch_mix.sv patch_serial.sv idwt.sv stitch.sv)
list(TRANSFORM GV_CORE_SV PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
set(GV_CORE_SV ${GV_CORE_SV} PARENT_SCOPE)

# gv_core_sim_config(target [-Gname=value ...]): the core verilated with those parameters.
function(gv_core_sim_config target)
  add_library(${target} STATIC ${CMAKE_CURRENT_SOURCE_DIR}/sim/core_sim.cpp ${CMAKE_CURRENT_SOURCE_DIR}/sim/stimulus.cpp)
  verilate(${target} SOURCES ${GV_CORE_SV} TOP_MODULE gv_core PREFIX Vgv_core INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
           VERILATOR_ARGS -Wall --assert -x-assign unique -x-initial unique ${ARGN})
  target_link_libraries(${target} PUBLIC gv_firmware gv_host)
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_options(${target} PRIVATE -Wno-unused-parameter -Wno-format -Wno-pedantic)
endfunction()
# The fast configuration (grids up to 257, 256 patches, affine and blend one sample per clock).
gv_core_sim_config(gv_core_sim)
# The low-area configuration of the iCE40 UP5K (docs/hardware.md): grids up to 65, up to 16
# patches, affine and blend serial, two responses queued per read stream (full rate at the
# latency of 1 of the SPRAM).
set(GV_LOWAREA_PARAMS -GMaxGrid=65 -GPatchBits=4 -GRspDepth=2 "-GSerial=1'b1")
set(GV_LOWAREA_PARAMS ${GV_LOWAREA_PARAMS} PARENT_SCOPE)
gv_core_sim_config(gv_core_sim_lowarea ${GV_LOWAREA_PARAMS})
