# gv play and gv device: usage, errors without a board, and playback through the emulated board
# (the firmware on the RTL core behind umockdev's usbdevfs node) of a synthetic stream, a
# damaged copy and, when ../shared/data is present, real cowheavy frames at 65².
# Run by ctest as: cmake -DGV=... -DWORK=... -DDATA=... -P this.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
include(${CMAKE_CURRENT_LIST_DIR}/cli_common.cmake)

run(0 ${GV} play --help)
expect_in("${LAST_OUT}" "Usage: gv play")
run(0 ${GV} device --help)
expect_in("${LAST_OUT}" "Usage: gv device")
run(2 ${GV} play ${WORK}/x.gv)                        # neither --device nor --emulated
run(2 ${GV} play ${WORK}/x.gv --device --emulated)    # both
run(2 ${GV} play ${WORK}/x.gv --emulated --id 12:zz)
expect_in("${LAST_ERR}" "--id wants VID:PID")
run(0 ${GV} device list --id 1209:7fff)
expect_in("${LAST_OUT}" "no gv board 1209:7fff attached")

run(0 ${GV} synth --sequence ball --size 33 --frames 8 --gop 4 --bframes 1 -o ${WORK}/b.gv)
run(1 ${GV} play ${WORK}/b.gv --device --id 1209:7fff)
expect_in("${LAST_ERR}" "no board 1209:7fff attached")
run(0 ${GV} play ${WORK}/b.gv --emulated)
expect_in("${LAST_OUT}" "8 frames, 8 equal to the model's: every frame matched bit for bit")
# The stream from standard input: gv re-runs itself under umockdev before it reads it.
execute_process(COMMAND ${GV} play - --emulated INPUT_FILE ${WORK}/b.gv RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "8 frames, 8 equal to the model's")
  message(FATAL_ERROR "gv play - --emulated < b.gv: exit ${rc}\n${out}\n${err}")
endif()
run(0 ${GV} play ${WORK}/b.gv --emulated --lod 1)
expect_in("${LAST_OUT}" "every frame matched bit for bit")

# --readback writes what gv decode -o writes, byte for byte; an existing file stays unless -y.
run(0 ${GV} play ${WORK}/b.gv --emulated --readback ${WORK}/back.raw)
expect_in("${LAST_OUT}" "8 frames read back")
run(0 ${GV} decode ${WORK}/b.gv -o ${WORK}/model.raw)
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${WORK}/back.raw ${WORK}/model.raw RESULT_VARIABLE same)
if(NOT same EQUAL 0)
  message(FATAL_ERROR "gv play --readback wrote other samples than gv decode -o")
endif()
run(1 ${GV} play ${WORK}/b.gv --emulated --readback ${WORK}/back.raw)
expect_in("${LAST_ERR}" "exists")

# Every conformance vector through gv play --emulated.
file(GLOB vectors ${CMAKE_CURRENT_LIST_DIR}/vectors/*.gv)
foreach(v ${vectors})
  run(0 ${GV} play ${v} --emulated)
  expect_in("${LAST_OUT}" "every frame matched bit for bit")
endforeach()

# A byte flipped in a P-frame's payload: the board reports it, the model agrees on every
# frame it decodes, the exit status says something was wrong.
file(READ ${WORK}/b.gv hex HEX)
string(LENGTH "${hex}" n)
math(EXPR at "${n} * 3 / 5")
math(EXPR at "${at} - ${at} % 2")
string(SUBSTRING "${hex}" 0 ${at} head)
math(EXPR rest "${at} + 2")
string(SUBSTRING "${hex}" ${rest} -1 tail)
string(SUBSTRING "${hex}" ${at} 2 byte)
if(byte STREQUAL "00")
  set(byte "ff")
else()
  set(byte "00")
endif()
file(WRITE ${WORK}/hex.txt "${head}${byte}${tail}")
execute_process(COMMAND xxd -r -p ${WORK}/hex.txt ${WORK}/bad.gv RESULT_VARIABLE rc)
run(1 ${GV} play ${WORK}/bad.gv --emulated)
expect_in("${LAST_ERR}" "the board reports")

if(EXISTS ${DATA}/cowheavy/1.obj)
  set(list "")
  foreach(i RANGE 1 12)
    list(APPEND list ${DATA}/cowheavy/${i}.obj)
  endforeach()
  string(REPLACE ";" "," list "${list}")
  run(0 ${GV} prepare ${list} -o ${WORK}/cow --size 65)
  run(0 ${GV} encode ${WORK}/cow -o ${WORK}/cow.gv --bpv 4 --gop 6 --bframes 1)
  run(0 ${GV} play ${WORK}/cow.gv --emulated)
  expect_in("${LAST_OUT}" "12 frames, 12 equal to the model's: every frame matched bit for bit")
else()
  message(STATUS "usb_cli_test: ${DATA}/cowheavy not found (the shared data set): cowheavy playback skipped")
endif()
