# The firmware as a bare-metal RV32IMAC program for QEMU's `virt` machine (qemu-system-riscv32),
# cross-compiled with rv32.cmake: the model's decoder, the device program (device, player, core driver, MD5)
# and the software core behind its CoreBus, with semihosting for the stream file and the output.
# Built by the main build as an external project (firmware/CMakeLists.txt); run by
# tests/qemu_test.cmake and scripts/mcu_bench.sh.
cmake_minimum_required(VERSION 3.20)
project(gv_firmware_rv32 CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE MinSizeRel)
endif()
set(root ${CMAKE_CURRENT_SOURCE_DIR}/../..)

# QEMU virt: RAM from 0x80000000; 4 MiB for the code, the rest (RAM_MIB in all) for data.
set(GV_QEMU_RAM_MIB 64 CACHE STRING "RAM of the QEMU machine, MiB")
set(GV_STACK_BYTES 131072)
math(EXPR data_size "(${GV_QEMU_RAM_MIB} - 4) * 1048576")

add_executable(gv_fw_rv32
  main.cpp
  ${root}/firmware/core_driver.cpp ${root}/firmware/core_timing.cpp ${root}/firmware/device.cpp ${root}/firmware/md5.cpp ${root}/firmware/soft_core.cpp
  ${root}/model/bits.cpp ${root}/model/entropy.cpp ${root}/model/idwt.cpp ${root}/model/syntax.cpp
  ${root}/model/weights.cpp ${root}/model/affine.cpp ${root}/model/blend.cpp ${root}/model/stitch.cpp ${root}/model/kernels.cpp
  ${root}/model/decoder.cpp)
set_target_properties(gv_fw_rv32 PROPERTIES SUFFIX .elf)
target_include_directories(gv_fw_rv32 PRIVATE ${root})
target_compile_definitions(gv_fw_rv32 PRIVATE GV_STACK_BYTES=${GV_STACK_BYTES})
target_compile_options(gv_fw_rv32 PRIVATE -fno-exceptions -fno-rtti -fno-threadsafe-statics
  -fno-use-cxa-atexit -fno-asynchronous-unwind-tables -ffunction-sections -fdata-sections -Wall -Wextra)
# Linked by the C driver: there is no libstdc++ for this target, and nothing here needs one.
set(CMAKE_CXX_LINK_EXECUTABLE "riscv64-unknown-elf-gcc <FLAGS> <CMAKE_CXX_LINK_FLAGS> <LINK_FLAGS> <OBJECTS> -o <TARGET> <LINK_LIBRARIES>")
target_link_options(gv_fw_rv32 PRIVATE -Wl,--gc-sections
  -Wl,--defsym=__flash=0x80000000 -Wl,--defsym=__flash_size=0x400000
  -Wl,--defsym=__ram=0x80400000 -Wl,--defsym=__ram_size=${data_size}
  -Wl,--defsym=__stack_size=${GV_STACK_BYTES} -Wl,-Map=gv_fw_rv32.map)
