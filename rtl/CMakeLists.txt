# The decoder core under Verilator (rtl/sim): gv_core_sim is the verilated core with its memory
# model and the firmware driving it, used by the core co-simulation and by `gv rtl`.
find_package(verilator REQUIRED HINTS $ENV{VERILATOR_ROOT})
set(GV_CORE_SV gv_reg_pkg.sv gv_core.sv gv_core_regs.sv fifo_sync.sv affine.sv blend.sv patch_mix.sv idwt.sv stitch.sv)
list(TRANSFORM GV_CORE_SV PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
set(GV_CORE_SV ${GV_CORE_SV} PARENT_SCOPE)

add_library(gv_core_sim STATIC sim/core_sim.cpp sim/stimulus.cpp)
verilate(gv_core_sim SOURCES ${GV_CORE_SV} TOP_MODULE gv_core PREFIX Vgv_core INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
         VERILATOR_ARGS -Wall --assert -x-assign unique -x-initial unique)
target_link_libraries(gv_core_sim PUBLIC gv_firmware gv_host)
target_include_directories(gv_core_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(gv_core_sim PRIVATE -Wno-unused-parameter -Wno-format -Wno-pedantic)
