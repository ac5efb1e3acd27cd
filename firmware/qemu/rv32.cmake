# CMake toolchain for the firmware on RV32IMAC, bare metal, with picolibc's semihosting
# library (Debian: gcc-riscv64-unknown-elf, picolibc-riscv64-unknown-elf).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR riscv32)
set(CMAKE_C_COMPILER riscv64-unknown-elf-gcc)
set(CMAKE_CXX_COMPILER riscv64-unknown-elf-g++)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)  # no C++ runtime to link a test program against
set(GV_RV32_FLAGS "-march=rv32imac -mabi=ilp32 --specs=picolibc.specs")
set(CMAKE_C_FLAGS_INIT "${GV_RV32_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${GV_RV32_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "--oslib=semihost --crt0=semihost")  # the compile flags come too
