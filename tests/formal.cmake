# One bounded formal check (ctest -L formal): Yosys reads the harness and the RTL with -formal,
# writes SMT-LIB 2, and yosys-smtbmc with z3 either proves every assertion for DEPTH clocks under
# the harness's assumptions (MODE prove) or finds a trace reaching every cover statement within
# DEPTH clocks (MODE cover: the proof is not vacuous). The trace of a failure is written as VCD
# beside the SMT file.
#   cmake -DTOP=x_fv -DSOURCES="a.sv;b.sv" -DINCLUDES="dir;dir" -DDEPTH=N -DMODE=prove|cover
#         [-DPARAMS="Name=value;..."] [-DTAG=name] -DOUT=dir -DYOSYS=... -DSMTBMC=... -P formal.cmake
file(MAKE_DIRECTORY ${OUT})
set(incs "")
foreach(d ${INCLUDES})
  string(APPEND incs " -I${d}")
endforeach()
string(REPLACE ";" " " srcs "${SOURCES}")
if(NOT TAG)
  set(TAG ${TOP})
endif()
set(chparam "")
foreach(p ${PARAMS})
  string(REPLACE "=" " " p "${p}")
  string(APPEND chparam "chparam -set ${p} ${TOP}; ")
endforeach()
set(smt ${OUT}/${TAG}.smt2)
execute_process(
  COMMAND ${YOSYS} -q -p "read_verilog -formal -sv${incs} ${srcs}; ${chparam}prep -top ${TOP}; memory_map; opt -fast; async2sync; dffunmap; write_smt2 ${smt}"
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "yosys could not read ${TOP}:\n${out}")
endif()
set(args -s z3 --unroll -t ${DEPTH} --dump-vcd ${OUT}/${TAG}.${MODE}.vcd)
if(MODE STREQUAL "cover")
  list(APPEND args -c)
endif()
execute_process(COMMAND ${SMTBMC} ${args} ${smt} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
# smtbmc's progress spinner goes to the terminal stream; keep the log lines.
string(REGEX MATCHALL "##[^\n]*" lines "${out}")
string(REPLACE ";" "\n" lines "${lines}")
message("${lines}")
if(NOT rc EQUAL 0 OR NOT out MATCHES "Status: PASSED")
  message(FATAL_ERROR "${TAG}: ${MODE} failed at depth ${DEPTH} (trace: ${OUT}/${TAG}.${MODE}.vcd)")
endif()
