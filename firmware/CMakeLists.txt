# The firmware: the decoder core's driver, the frame digest and the core's contract in software
# (the stand-in for the RTL under QEMU), built like the model's decoder (no exceptions or RTTI).
# gv_firmware_freestanding builds it -ffreestanding for tests/freestanding_check.cmake.
add_library(gv_firmware STATIC core_driver.cpp core_timing.cpp device.cpp md5.cpp soft_core.cpp)
target_link_libraries(gv_firmware PUBLIC gv_model)
target_compile_options(gv_firmware PRIVATE -fno-exceptions -fno-rtti)

add_library(gv_firmware_freestanding OBJECT core_driver.cpp core_timing.cpp device.cpp md5.cpp soft_core.cpp)
target_include_directories(gv_firmware_freestanding PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(gv_firmware_freestanding PRIVATE -ffreestanding -fno-exceptions -fno-rtti
  -fno-threadsafe-statics -fno-asynchronous-unwind-tables -Os)
if(GV_SANITIZE)  # the freestanding check counts every external symbol: no sanitizer runtime here
  target_compile_options(gv_firmware_freestanding PRIVATE -fno-sanitize=all)
endif()

# The firmware as a bare-metal RV32 program for QEMU (firmware/qemu/), cross-compiled as a
# project of its own with Debian's RISC-V GCC and picolibc.
if(GV_QEMU)
  find_program(GV_RV32_CXX riscv64-unknown-elf-g++)
  find_program(GV_QEMU_RV32 qemu-system-riscv32)
  if(NOT GV_RV32_CXX OR NOT GV_QEMU_RV32)
    message(FATAL_ERROR "GV_QEMU: riscv64-unknown-elf-g++ or qemu-system-riscv32 not found. Install them with "
      "scripts/setup.sh --deps-only (gcc-riscv64-unknown-elf, picolibc-riscv64-unknown-elf, qemu-system-misc), "
      "or configure with -DGV_QEMU=OFF.")
  endif()
  include(ExternalProject)
  ExternalProject_Add(gv_fw_rv32
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/qemu
    BINARY_DIR ${CMAKE_CURRENT_BINARY_DIR}/rv32
    CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${CMAKE_CURRENT_SOURCE_DIR}/qemu/rv32.cmake
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON
    BUILD_BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/rv32/gv_fw_rv32.elf)
  set(GV_FW_RV32_ELF ${CMAKE_CURRENT_BINARY_DIR}/rv32/gv_fw_rv32.elf CACHE INTERNAL "the firmware for QEMU")
endif()
