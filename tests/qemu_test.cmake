# One stream through the firmware on RV32 under QEMU (firmware/qemu/main.cpp): its frame lines
# ("display md5", decode order) must equal WANT, and it must exit 0 (no failed packet).
# -DQEMU=qemu-system-riscv32 -DELF=gv_fw_rv32.elf -DSTREAM=x.gv -DLOD=k -DWANT=x.md5
set(args "arg=${STREAM}")
if(NOT LOD EQUAL 0)
  string(APPEND args ",arg=${LOD}")
endif()
execute_process(
  COMMAND ${QEMU} -machine virt -cpu rv32 -m 64M -bios none -kernel ${ELF} -display none -serial none
          -monitor none -icount shift=0 -chardev stdio,id=semi
          -semihosting-config enable=on,target=native,chardev=semi,${args}
  OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc TIMEOUT 540)
string(REGEX REPLACE "(^|\n)#[^\n]*" "" frames "${out}")
string(REGEX REPLACE "^\n+" "" frames "${frames}")
file(READ ${WANT} want)
if(NOT frames STREQUAL want)
  message(FATAL_ERROR "${STREAM} (lod ${LOD}) under QEMU: the frames differ from ${WANT}\n--- QEMU:\n${out}\n--- wanted:\n${want}${err}")
endif()
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${STREAM} under QEMU: exit status ${rc}\n${out}${err}")
endif()
string(REGEX MATCH "# summary[^\n]*" summary "${out}")
string(REGEX MATCH "# stack[^\n]*" stack "${out}")
message(STATUS "${STREAM} lod ${LOD}: ${summary}; ${stack}")
