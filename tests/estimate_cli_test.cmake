# gv estimate end to end: the report of one device, its options' errors, a sweep's CSV and plot
# (never over an existing file), the sweep's figures moving as the model says they must (the
# core's time halves when its clock doubles, and the frame rate rises), a sequence encoded at
# each bit rate of a bpv sweep, and a stream the device refuses. Run by ctest as:
# cmake -DGV=... -DWORK=... -DVECTORS=... -P this.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
include(${CMAKE_CURRENT_LIST_DIR}/cli_common.cmake)
set(V ${VECTORS}/gop_ball65_global_dd137.gv)

run(0 ${GV} estimate ${V} -q)
expect_in("${LAST_OUT}" "on up5k: low-area core at 24 MHz")
expect_in("${LAST_OUT}" "[0-9.]+ frames/s, latency [0-9.]+ ms per frame; per frame: link")
expect_in("${LAST_OUT}" "bound by the (link|MCU|memory|core)")
run(0 ${GV} estimate ${V} --device ext257 --no-md5 -q)
expect_in("${LAST_OUT}" "on ext257: fast core at 100 MHz, MCU 400 MHz x CPI 1, shared memory 400 MB/s, USB high speed\n")

run(2 ${GV} estimate ${V} --device nope)
expect_in("${LAST_ERR}" "--device: unknown device 'nope' \\(up5k, ext257\\)")
run(2 ${GV} estimate ${V} --link usb3)
expect_in("${LAST_ERR}" "--link usb3: usb-fs, usb-hs or spi")
run(2 ${GV} estimate ${V} --core-mhz 0)
run(2 ${GV} estimate ${V} --sweep core-mhz=12:24:12)
expect_in("${LAST_ERR}" "--sweep writes its table to --csv FILE")
run(2 ${GV} estimate ${V} --sweep volts=1,2 --csv ${WORK}/x.csv)
expect_in("${LAST_ERR}" "--sweep volts: core-mhz")
run(2 ${GV} estimate ${V} --sweep bpv=1,2 --csv ${WORK}/x.csv)
expect_in("${LAST_ERR}" "--sweep bpv needs a sequence")
run(2 ${GV} estimate ${V} --plot ${WORK}/x.png)
expect_absent(${WORK}/x.csv)
expect_absent(${WORK}/x.png)

# A clock sweep: one row per value; the core's milliseconds scale as 1/clock, the rest not.
run(0 ${GV} estimate ${V} --sweep core-mhz=12,24,48 --csv ${WORK}/clock.csv --plot ${WORK}/clock.png -q)
file(STRINGS ${WORK}/clock.csv rows)
list(LENGTH rows n)
if(NOT n EQUAL 4)
  message(FATAL_ERROR "clock.csv: ${n} lines, expected a header and 3 rows")
endif()
list(GET rows 1 r12)
list(GET rows 2 r24)
list(GET rows 3 r48)
string(REPLACE "," ";" r12 "${r12}")
string(REPLACE "," ";" r24 "${r24}")
string(REPLACE "," ";" r48 "${r48}")
list(GET r12 7 core12)
list(GET r24 7 core24)
list(GET r12 2 fps12)
list(GET r48 2 fps48)
list(GET r12 5 mcu12)
list(GET r48 5 mcu48)
if(NOT (core12 GREATER core24 AND fps48 GREATER fps12 AND mcu12 STREQUAL mcu48))
  message(FATAL_ERROR "clock sweep: core ${core12} ms at 12 MHz vs ${core24} at 24, fps ${fps12} vs ${fps48} at 48, MCU ${mcu12} vs ${mcu48}")
endif()
run(0 awk -F, "NR == 2 { a = $8 } NR == 3 { b = $8 } END { exit !(a / b > 1.99 && a / b < 2.01) }" ${WORK}/clock.csv)
file(SIZE ${WORK}/clock.png png)
if(png LESS 1000)
  message(FATAL_ERROR "clock.png: ${png} bytes")
endif()
run(1 ${GV} estimate ${V} --sweep core-mhz=12,24 --csv ${WORK}/clock.csv)  # exists: not replaced
file(STRINGS ${WORK}/clock.csv rows2)
list(LENGTH rows2 n2)
if(NOT n2 EQUAL 4)
  message(FATAL_ERROR "clock.csv was replaced without --overwrite")
endif()
run(0 ${GV} estimate ${V} --sweep core-mhz=12,24 --csv ${WORK}/clock.csv -y -q)

# A bit-rate sweep of a sequence: each rate encoded, then run; more bits, more MCU time.
run(0 ${GV} synth --sequence ball --size 65 --frames 6 --gop 6 -o ${WORK}/ball.gv -q)
run(0 ${GV} decode ${WORK}/ball.gv -o ${WORK}/ball_%04d.obj -q)
run(0 ${GV} prepare "${WORK}/ball_0001.obj,${WORK}/ball_0002.obj,${WORK}/ball_0003.obj,${WORK}/ball_0004.obj" -o ${WORK}/prep --size 65 -q)
run(0 ${GV} estimate ${WORK}/prep --sweep bpv=1,8 --csv ${WORK}/rate.csv -q)
run(0 awk -F, "NR == 2 { a = $6 } NR == 3 { b = $6 } END { exit !(b > a) }" ${WORK}/rate.csv)

# The low-area core takes grids up to 65: a 129x129 stream is refused, with the firmware's error.
run(0 ${GV} synth --size 129 --frames 2 -o ${WORK}/big.gv -q)
run(1 ${GV} estimate ${WORK}/big.gv -q)
expect_in("${LAST_OUT}" "the device decoded 0 frames; first error at byte 0")
run(0 ${GV} estimate ${WORK}/big.gv --device ext257 -q)

# Not a stream.
file(WRITE ${WORK}/junk.gv "not a stream")
run(1 ${GV} estimate ${WORK}/junk.gv)
expect_in("${LAST_ERR}" "junk.gv: not a gv stream")
