# GoogleTest suites under CTest. Labels: model, host, firmware, robustness, vectors, cli.
find_package(GTest REQUIRED)
include(GoogleTest)

function(gv_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE gv_host GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE GV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

gv_test(model_entropy_test model model_entropy_test.cpp)
gv_test(model_idwt_test model model_idwt_test.cpp)
gv_test(model_kernels_test model model_kernels_test.cpp)
gv_test(model_syntax_test model model_syntax_test.cpp)
gv_test(decoder_test model decoder_test.cpp)
gv_test(vectors_test vectors vectors_test.cpp)
gv_test(web_decoder_test web web_decoder_test.cpp)
target_link_libraries(web_decoder_test PRIVATE gv_web_decoder)
gv_test(geometry_test host geometry_test.cpp)
gv_test(gltf_test host gltf_test.cpp)
find_package(meshoptimizer REQUIRED)
target_link_libraries(gltf_test PRIVATE meshoptimizer::meshoptimizer)  # the compressed test files
gv_test(encoder_test host encoder_test.cpp)
gv_test(safety_test host safety_test.cpp)
gv_test(vertex_test model vertex_test.cpp)
gv_test(firmware_test firmware firmware_test.cpp)
target_link_libraries(firmware_test PRIVATE gv_firmware)
# checkasm (tests/checkasm): every fast kernel against the model on random inputs, the seed printed
# (GV_SEED when set). `checkasm --bench` times both.
add_executable(checkasm checkasm/checkasm.cpp)
target_link_libraries(checkasm PRIVATE gv_fast)
target_include_directories(checkasm PRIVATE ${PROJECT_SOURCE_DIR})
add_test(NAME checkasm COMMAND checkasm --cases 300)
set_tests_properties(checkasm PROPERTIES LABELS fast)

# The public library alone, as a program outside the tree sees it (lib/gv/gv.hpp).
add_executable(lib_test lib_test.cpp)
target_link_libraries(lib_test PRIVATE gv_lib GTest::gtest_main)
target_include_directories(lib_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(lib_test PRIVATE GV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(lib_test PROPERTIES LABELS host DISCOVERY_TIMEOUT 60)

# The robustness suite links its own copy of the model built with AddressSanitizer and
# UndefinedBehaviorSanitizer, so an out-of-bounds read or an overflow fails the test.
get_target_property(GV_MODEL_SOURCES gv_model SOURCES)
list(TRANSFORM GV_MODEL_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/model/)
add_executable(robustness_test robustness_test.cpp ${GV_MODEL_SOURCES}
  ${PROJECT_SOURCE_DIR}/model/entropy_enc.cpp ${PROJECT_SOURCE_DIR}/model/syntax_enc.cpp)
target_include_directories(robustness_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(robustness_test PRIVATE -fsanitize=address,undefined -fno-sanitize-recover=all -O1 -g)
target_link_options(robustness_test PRIVATE -fsanitize=address,undefined)
target_link_libraries(robustness_test PRIVATE GTest::gtest_main)
gtest_discover_tests(robustness_test PROPERTIES LABELS robustness DISCOVERY_TIMEOUT 60)

add_subdirectory(fuzz)

# The firmware on RV32 under QEMU (firmware/qemu/): every conformance vector, at every level of
# detail it records, decoded by the cross-built firmware over the software core, with the
# recorded MD5s.
if(GV_QEMU)
  file(GLOB md5s ${CMAKE_CURRENT_SOURCE_DIR}/vectors/*.md5)
  foreach(want ${md5s})
    get_filename_component(name ${want} NAME_WE)
    set(lod 0)
    set(test qemu.${name})
    if(want MATCHES "\\.lod([0-9]+)\\.md5$")
      set(lod ${CMAKE_MATCH_1})
      set(test qemu.${name}.lod${lod})
    endif()
    add_test(NAME ${test} COMMAND ${CMAKE_COMMAND} -DQEMU=${GV_QEMU_RV32} -DELF=${GV_FW_RV32_ELF}
             -DSTREAM=${CMAKE_CURRENT_SOURCE_DIR}/vectors/${name}.gv -DLOD=${lod} -DWANT=${want}
             -P ${CMAKE_CURRENT_SOURCE_DIR}/qemu_test.cmake)
    set_tests_properties(${test} PROPERTIES LABELS qemu TIMEOUT 600)
  endforeach()
endif()

# The conformance-vector generator (tests/vectors/README.md).
add_executable(make_vectors vectors/make_vectors.cpp)
target_link_libraries(make_vectors PRIVATE gv_host)

# Command-line behaviour: help, bad input, exit codes, no partial files.
add_test(NAME cli_test COMMAND ${CMAKE_COMMAND} -DGV=$<TARGET_FILE:gv> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli -DRTL=${GV_BUILD_RTL}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.cmake)
set_tests_properties(cli_test PROPERTIES LABELS cli)
add_test(NAME safety_cli_test COMMAND ${CMAKE_COMMAND} -DGV=$<TARGET_FILE:gv> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/safety -DRTL=${GV_BUILD_RTL}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/safety_cli_test.cmake)
set_tests_properties(safety_cli_test PROPERTIES LABELS cli)
add_test(NAME cli_options_test COMMAND ${CMAKE_COMMAND} -DGV=$<TARGET_FILE:gv> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_options
         -DREADME=${PROJECT_SOURCE_DIR}/README.md -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_options_test.cmake)
set_tests_properties(cli_options_test PROPERTIES LABELS cli)
add_test(NAME estimate_cli_test COMMAND ${CMAKE_COMMAND} -DGV=$<TARGET_FILE:gv> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/estimate
         -DVECTORS=${PROJECT_SOURCE_DIR}/tests/vectors -P ${CMAKE_CURRENT_SOURCE_DIR}/estimate_cli_test.cmake)
set_tests_properties(estimate_cli_test PROPERTIES LABELS "cli;platform" ENVIRONMENT SYSC_DISABLE_COPYRIGHT_MESSAGE=1)
# gv decode's glTF through the Khronos validator (npm, installed by scripts/setup.sh).
find_program(GV_NODE node REQUIRED)
find_program(GV_GLTFPACK gltfpack)  # Debian's gltfpack (scripts/setup.sh); the test says so if it is missing
add_test(NAME gltf_export_test COMMAND ${CMAKE_COMMAND} -DGV=$<TARGET_FILE:gv> -DNODE=${GV_NODE} -DGLTFPACK=${GV_GLTFPACK}
         -DVALIDATOR=${CMAKE_CURRENT_SOURCE_DIR}/gltf/validate.mjs -DWORK=${CMAKE_CURRENT_BINARY_DIR}/gltf_export
         -P ${CMAKE_CURRENT_SOURCE_DIR}/gltf_export_test.cmake)
set_tests_properties(gltf_export_test PROPERTIES LABELS "cli;gltf")

# The web player in headless Chromium (tests/web/web_test.mjs; playwright-core from web/node_modules):
# the WebAssembly decoder's MD5s against gv decode's on every vector and level, a damaged and a
# throttled stream through gv view, and a drawn frame against a reference rendering.
if(GV_WEB AND NOT GV_SANITIZE)
  find_program(GV_CHROMIUM chromium REQUIRED)
  add_test(NAME web_test COMMAND ${GV_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/web_test.mjs --gv $<TARGET_FILE:gv>
           --web ${PROJECT_SOURCE_DIR}/web --vectors ${CMAKE_CURRENT_SOURCE_DIR}/vectors
           --work ${CMAKE_CURRENT_BINARY_DIR}/web_test --chromium ${GV_CHROMIUM} --data ${PROJECT_SOURCE_DIR}/../shared/data)
  set_tests_properties(web_test PROPERTIES LABELS "web;browser" TIMEOUT 1200)
endif()

if(NOT GV_SANITIZE)  # Python and the installed example load libgv without a sanitizer runtime: once, in the first build
# The installed package from outside the tree (find_package, pkg-config, Python, man, completion).
add_test(NAME install_test COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSRC=${PROJECT_SOURCE_DIR}
         -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install -DPYTHON=${Python3_EXECUTABLE} -DPYDIR=${GV_PYTHON_DIR}
         -DCXX=${CMAKE_CXX_COMPILER} -DGENERATOR=${CMAKE_GENERATOR} -DWEB=${GV_WEB}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(install_test PROPERTIES LABELS install TIMEOUT 600)
# The Python module in the build tree: NumPy decode of every vector, encode, evaluate, errors.
add_test(NAME python_test COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PROJECT_BINARY_DIR}/python GV_BIN=$<TARGET_FILE:gv>
         ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_gv.py ${CMAKE_CURRENT_SOURCE_DIR}/vectors)
set_tests_properties(python_test PROPERTIES LABELS python)
endif()

# The decoder compiles freestanding (firmware): no allocation, exceptions or C++ runtime.
add_test(NAME freestanding_check COMMAND ${CMAKE_COMMAND} "-DOBJECTS=$<JOIN:$<TARGET_OBJECTS:gv_model_freestanding>;$<TARGET_OBJECTS:gv_firmware_freestanding>, >"
         -P ${CMAKE_CURRENT_SOURCE_DIR}/freestanding_check.cmake)
set_tests_properties(freestanding_check PROPERTIES LABELS model)

# The platform model (platform/): the simulated devices decode every vector with the model's MD5s.
add_executable(platform_test platform_test.cpp)
target_link_libraries(platform_test PRIVATE gv_platform gv_host GTest::gtest_main)
target_compile_definitions(platform_test PRIVATE GV_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GV_SANITIZED=$<BOOL:${GV_SANITIZE}>)
gtest_discover_tests(platform_test PROPERTIES LABELS platform ENVIRONMENT SYSC_DISABLE_COPYRIGHT_MESSAGE=1 DISCOVERY_TIMEOUT 60)

# RTL co-simulation under Verilator (rtl/*.sv against model/), and lint with -Wall.
find_package(verilator REQUIRED HINTS $ENV{VERILATOR_ROOT})
# gv_cosim(kernel [helper ...] [VARIANT name [TOP module] PARAMS Name=value ...]): rtl/<kernel>.sv
# with the rtl/<helper>.sv it instantiates; a VARIANT is the same test built against the kernel
# verilated with PARAMS (or against another module of the same ports, TOP), its tests named
# <name>.<Suite>.<Test> and compiled with GV_<NAME> defined.
function(gv_cosim kernel)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "VARIANT;TOP" "PARAMS")
  set(top ${kernel})
  if(arg_TOP)
    set(top ${arg_TOP})
  endif()
  set(srcs ${PROJECT_SOURCE_DIR}/rtl/${kernel}.sv)
  foreach(h ${arg_UNPARSED_ARGUMENTS})
    list(APPEND srcs ${PROJECT_SOURCE_DIR}/rtl/${h}.sv)
  endforeach()
  set(stem ${kernel})  # <stem>_cosim_test and <stem>_lint
  set(gparams "")
  set(prefix "")
  if(arg_VARIANT)
    set(stem ${kernel}_${arg_VARIANT})
    foreach(p ${arg_PARAMS})
      list(APPEND gparams -G${p})
    endforeach()
    set(prefix "${arg_VARIANT}.")
  endif()
  set(target ${stem}_cosim_test)
  add_executable(${target} cosim/${kernel}_cosim_test.cpp)
  gv_verilate(${target} SOURCES ${srcs} TOP_MODULE ${top} INCLUDE_DIRS ${PROJECT_SOURCE_DIR}/rtl
           PREFIX V${kernel} VERILATOR_ARGS -Wall --assert -x-assign unique -x-initial unique ${gparams})
  target_link_libraries(${target} PRIVATE gv_host GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE GV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(arg_VARIANT)
    string(TOUPPER ${arg_VARIANT} v)
    target_compile_definitions(${target} PRIVATE GV_${v}=1)
  endif()
  # Verilator's generated sources compile into the target: spare them our pedantic warnings.
  target_compile_options(${target} PRIVATE -Wno-unused-parameter -Wno-format -Wno-pedantic)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  gtest_discover_tests(${target} TEST_PREFIX "${prefix}" PROPERTIES LABELS cosim DISCOVERY_TIMEOUT 60)
  add_test(NAME ${stem}_lint COMMAND verilator --lint-only -Wall -I${PROJECT_SOURCE_DIR}/rtl --top-module ${top} ${gparams} ${srcs})
  set_tests_properties(${stem}_lint PROPERTIES LABELS lint)
endfunction()
gv_cosim(affine patch_mix patch_serial)
gv_cosim(affine patch_mix patch_serial VARIANT serial PARAMS Serial=1'b1)
gv_cosim(idwt)
gv_cosim(idwt idwt_serial VARIANT serial TOP idwt_serial)
gv_cosim(blend patch_mix patch_serial)
gv_cosim(blend patch_mix patch_serial VARIANT serial PARAMS Serial=1'b1)
gv_cosim(stitch)
gv_cosim(spi_target)
gv_cosim(spi_target VARIANT quad PARAMS Lanes=4)
gv_cosim(spi_target VARIANT narrow PARAMS Lanes=4 BeatBits=16)
# The board top level (SPI target, memory, the low-area core) through its pins.
set(GV_BOARD_SV ${PROJECT_SOURCE_DIR}/rtl/gv_reg_pkg.sv ${PROJECT_SOURCE_DIR}/rtl/gv_board.sv
    ${PROJECT_SOURCE_DIR}/rtl/spi_target.sv ${PROJECT_SOURCE_DIR}/rtl/spram_ctrl.sv ${GV_CORE_SV})
list(REMOVE_DUPLICATES GV_BOARD_SV)
add_executable(board_cosim_test cosim/board_cosim_test.cpp)
gv_verilate(board_cosim_test SOURCES ${GV_BOARD_SV} TOP_MODULE gv_board PREFIX Vgv_board
            INCLUDE_DIRS ${PROJECT_SOURCE_DIR}/rtl VERILATOR_ARGS -Wall --assert -x-assign unique -x-initial unique)
target_link_libraries(board_cosim_test PRIVATE gv_host gv_firmware GTest::gtest_main)
target_compile_options(board_cosim_test PRIVATE -Wno-unused-parameter -Wno-format -Wno-pedantic)
target_include_directories(board_cosim_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(board_cosim_test PRIVATE GV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(board_cosim_test PROPERTIES LABELS cosim DISCOVERY_TIMEOUT 60)
add_test(NAME gv_board_lint COMMAND verilator --lint-only -Wall -I${PROJECT_SOURCE_DIR}/rtl --top-module gv_board ${GV_BOARD_SV})
set_tests_properties(gv_board_lint PROPERTIES LABELS lint)

# The decoder core: lockstep with the model through the firmware and the memory model (rtl/sim).
# The register contract: rtl/gv_reg_pkg.sv, firmware/core_regs.hpp and the tables of
# docs/registers.md must be what scripts/regtool.py makes of rtl/gv_core_regs.json.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME regtool_check COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/regtool.py --check)
set_tests_properties(regtool_check PROPERTIES LABELS lint)

if(GV_BUILD_RTL)
  # The kernels for high-level synthesis (hls/): gv_hls_test(kernel [helper ...]) builds
  # tests/hls/<kernel>_hls_test.cpp, one SystemC simulation of hls/<kernel>.hpp beside
  # rtl/<kernel>.sv verilated with --sc, both compared with the model.
  function(gv_hls_test kernel)
    set(srcs ${PROJECT_SOURCE_DIR}/rtl/${kernel}.sv)
    foreach(h ${ARGN})
      list(APPEND srcs ${PROJECT_SOURCE_DIR}/rtl/${h}.sv)
    endforeach()
    set(target ${kernel}_hls_test)
    add_executable(${target} hls/${kernel}_hls_test.cpp)
    gv_verilate_sc(${target} SOURCES ${srcs} TOP_MODULE ${kernel} INCLUDE_DIRS ${PROJECT_SOURCE_DIR}/rtl
                   PREFIX V${kernel} VERILATOR_ARGS -Wall --assert -x-assign unique -x-initial unique)
    target_link_libraries(${target} PRIVATE gv_hls gv_host GTest::gtest)
    target_compile_definitions(${target} PRIVATE GV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_compile_options(${target} PRIVATE -Wno-unused-parameter -Wno-format -Wno-pedantic)
    target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
    gtest_discover_tests(${target} PROPERTIES LABELS hls ENVIRONMENT SYSC_DISABLE_COPYRIGHT_MESSAGE=1 DISCOVERY_TIMEOUT 60)
  endfunction()
  gv_hls_test(idwt)
  gv_hls_test(affine patch_mix patch_serial)
  gv_hls_test(blend patch_mix patch_serial)
  gv_hls_test(stitch)
  # The kernels stay inside SystemC's synthesizable subset (tests/hls/subset_check.py, with clang's
  # AST); the self-test plants each construct it rejects and requires it to be reported.
  find_program(GV_CLANGXX NAMES clang++ clang++-14 REQUIRED)
  file(GLOB GV_HLS_HEADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/hls/*.hpp)
  # A check of the sources, not of a build: once, in the first build.
  if(NOT GV_SANITIZE)
    add_test(NAME hls_subset_check COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/hls/subset_check.py
             --clang ${GV_CLANGXX} -I ${PROJECT_SOURCE_DIR} ${GV_HLS_HEADERS})
    add_test(NAME hls_subset_selftest COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/hls/subset_check.py
             --clang ${GV_CLANGXX} -I ${PROJECT_SOURCE_DIR} --self-test)
    set_tests_properties(hls_subset_check hls_subset_selftest PROPERTIES LABELS "hls;lint")
  endif()
endif()

if(GV_BUILD_RTL)
  # The core cosim, for each configuration: the fast one, and the low-area one (its tests named
  # lowarea.CoreCosim.*, compiled with GV_LOWAREA).
  add_executable(core_cosim_test cosim/core_cosim_test.cpp)
  target_link_libraries(core_cosim_test PRIVATE gv_core_sim GTest::gtest_main)
  target_compile_definitions(core_cosim_test PRIVATE GV_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GV_SANITIZED=$<BOOL:${GV_SANITIZE}>)
  gtest_discover_tests(core_cosim_test PROPERTIES LABELS cosim DISCOVERY_TIMEOUT 60)
  add_executable(core_lowarea_cosim_test cosim/core_cosim_test.cpp)
  target_link_libraries(core_lowarea_cosim_test PRIVATE gv_core_sim_lowarea GTest::gtest_main)
  target_compile_definitions(core_lowarea_cosim_test PRIVATE GV_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GV_LOWAREA=1 GV_SANITIZED=$<BOOL:${GV_SANITIZE}>)
  gtest_discover_tests(core_lowarea_cosim_test TEST_PREFIX lowarea. PROPERTIES LABELS cosim DISCOVERY_TIMEOUT 60)
  # The firmware as a USB device over the verilated core, both configurations.
  foreach(cfg "" _lowarea)
    add_executable(device${cfg}_cosim_test cosim/device_cosim_test.cpp)
    target_link_libraries(device${cfg}_cosim_test PRIVATE gv_core_sim${cfg} GTest::gtest_main)
    target_compile_definitions(device${cfg}_cosim_test PRIVATE GV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    set(prefix "")
    if(cfg)
      set(prefix "lowarea.")
    endif()
    gtest_discover_tests(device${cfg}_cosim_test TEST_PREFIX "${prefix}" PROPERTIES LABELS cosim DISCOVERY_TIMEOUT 60)
  endforeach()
  # libusb -> the emulated board (umockdev) -> the firmware -> the verilated core.
  find_program(GV_UMOCKDEV_WRAPPER umockdev-wrapper REQUIRED)
  add_executable(usb_cosim_test cosim/usb_cosim_test.cpp)
  target_link_libraries(usb_cosim_test PRIVATE gv_core_sim gv_usb GTest::gtest_main)
  target_compile_definitions(usb_cosim_test PRIVATE GV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(usb_cosim_test PROPERTIES CROSSCOMPILING_EMULATOR ${GV_UMOCKDEV_WRAPPER})
  # umockdev's preload comes before the sanitizer runtime in the library list: ASan is told so.
  gtest_discover_tests(usb_cosim_test
                       PROPERTIES LABELS usb ENVIRONMENT "ASAN_OPTIONS=verify_asan_link_order=0:detect_leaks=0:abort_on_error=1"
                       DISCOVERY_TIMEOUT 60)
  add_test(NAME usb_cli_test COMMAND ${CMAKE_COMMAND} -DGV=$<TARGET_FILE:gv> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/usb_cli
           -DDATA=${PROJECT_SOURCE_DIR}/../shared/data -P ${CMAKE_CURRENT_SOURCE_DIR}/usb_cli_test.cmake)
  set_tests_properties(usb_cli_test PROPERTIES LABELS "cli;usb" TIMEOUT 900
                       ENVIRONMENT "ASAN_OPTIONS=verify_asan_link_order=0:detect_leaks=0:abort_on_error=1")
  add_test(NAME gv_core_lint COMMAND verilator --lint-only -Wall -I${PROJECT_SOURCE_DIR}/rtl --top-module gv_core ${GV_CORE_SV})
  add_test(NAME gv_core_lowarea_lint COMMAND verilator --lint-only -Wall -I${PROJECT_SOURCE_DIR}/rtl --top-module gv_core
           ${GV_LOWAREA_PARAMS} ${GV_CORE_SV})
  set_tests_properties(gv_core_lint gv_core_lowarea_lint PROPERTIES LABELS lint)
  # The mutation check: each fault of tests/mutation/mutants.json planted in a copy of the RTL
  # (scripts/mutate.py), verilated into its own core, and caught by the co-simulation streams.
  option(GV_MUTATION "build and run the RTL mutants (ctest -L mutation)" ON)
  if(GV_MUTATION)
    set(mutate ${PROJECT_SOURCE_DIR}/scripts/mutate.py)
    set(mutants_json ${CMAKE_CURRENT_SOURCE_DIR}/mutation/mutants.json)
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${mutants_json} ${mutate} ${GV_CORE_SV})
    execute_process(COMMAND ${Python3_EXECUTABLE} ${mutate} --list OUTPUT_VARIABLE mutant_lines
                    RESULT_VARIABLE mutate_rc)
    if(NOT mutate_rc EQUAL 0)
      message(FATAL_ERROR "scripts/mutate.py --list failed")
    endif()
    string(REPLACE "\n" ";" mutant_lines "${mutant_lines}")
    function(gv_mutant_runner target core_lib expect)
      add_executable(${target} mutation/mutant_run.cpp)
      target_link_libraries(${target} PRIVATE ${core_lib})
      target_compile_definitions(${target} PRIVATE GV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
      add_test(NAME ${target} COMMAND ${target} --expect ${expect})
      set_tests_properties(${target} PROPERTIES LABELS mutation TIMEOUT 600)
    endfunction()
    gv_mutant_runner(mutant_control gv_core_sim none)  # the real core: every stream matches
    foreach(line IN LISTS mutant_lines)
      if(line STREQUAL "")
        continue()
      endif()
      string(REPLACE ":" ";" line "${line}")  # name:kernel:config
      list(GET line 0 name)
      list(GET line 1 expect)
      list(GET line 2 config)
      set(params)
      if(config STREQUAL "lowarea")
        set(params ${GV_LOWAREA_PARAMS})
      endif()
      set(dir ${CMAKE_CURRENT_BINARY_DIR}/mutants/${name})
      set(outs)
      foreach(f IN LISTS GV_CORE_SV)
        get_filename_component(base ${f} NAME)
        list(APPEND outs ${dir}/${base})
      endforeach()
      # Planted at configure time (verilate() reads its sources then); an edit of the RTL or of
      # the mutants reconfigures, which replants.
      execute_process(COMMAND ${Python3_EXECUTABLE} ${mutate} ${name} --out ${dir} ${GV_CORE_SV}
                      RESULT_VARIABLE mutate_rc)
      if(NOT mutate_rc EQUAL 0)
        message(FATAL_ERROR "scripts/mutate.py could not plant ${name}")
      endif()
      add_library(gv_core_sim_${name} STATIC ${PROJECT_SOURCE_DIR}/rtl/sim/core_sim.cpp)
      gv_verilate(gv_core_sim_${name} SOURCES ${outs} TOP_MODULE gv_core PREFIX Vgv_core
               INCLUDE_DIRS ${PROJECT_SOURCE_DIR}/rtl
               VERILATOR_ARGS --assert -x-assign unique -x-initial unique -Wno-fatal -Wno-lint -Wno-style ${params})
      target_link_libraries(gv_core_sim_${name} PUBLIC gv_firmware gv_host gv_stimulus)
      target_include_directories(gv_core_sim_${name} PUBLIC ${PROJECT_SOURCE_DIR})
      # -O1: a mutant's run stops at its first mismatch, so its build time outweighs its speed.
      target_compile_options(gv_core_sim_${name} PRIVATE -O1 -Wno-unused-parameter -Wno-format -Wno-pedantic)
      gv_mutant_runner(mutant_${name} gv_core_sim_${name} ${expect})
    endforeach()
  endif()
  # Bounded formal checks of the harnesses in rtl/formal/ (yosys-smtbmc with z3): the FIFO's
  # invariants and order, and each kernel's port protocol; each with a cover run showing the
  # proof's depth reaches a stalled result being taken.
  option(GV_FORMAL "run the bounded formal checks (ctest -L formal)" ON)
  if(GV_FORMAL)
    find_program(GV_YOSYS yosys REQUIRED)
    find_program(GV_SMTBMC yosys-smtbmc REQUIRED)
    find_program(GV_Z3 z3 REQUIRED)
    # gv_formal(top depth cover_depth file.sv ...): the harness rtl/formal/<top>.sv over those
    # files; GV_FORMAL_PARAMS (Name=value;...) and GV_FORMAL_TAG set parameters and name the test.
    function(gv_formal top depth cover_depth)
      set(tag ${top})
      if(GV_FORMAL_TAG)
        set(tag ${GV_FORMAL_TAG})
      endif()
      set(srcs)
      foreach(f ${ARGN})
        list(APPEND srcs ${PROJECT_SOURCE_DIR}/rtl/${f})
      endforeach()
      list(APPEND srcs ${PROJECT_SOURCE_DIR}/rtl/formal/${top}.sv)
      foreach(mode prove cover)
        set(d ${depth})
        if(mode STREQUAL "cover")
          set(d ${cover_depth})
        endif()
        if(d EQUAL 0)
          continue()
        endif()
        add_test(NAME formal_${tag}_${mode} COMMAND ${CMAKE_COMMAND} -DTOP=${top} -DTAG=${tag} "-DSOURCES=${srcs}"
                 "-DPARAMS=${GV_FORMAL_PARAMS}"
                 "-DINCLUDES=${PROJECT_SOURCE_DIR}/rtl;${PROJECT_SOURCE_DIR}/rtl/formal" -DDEPTH=${d} -DMODE=${mode}
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/formal/${mode} -DYOSYS=${GV_YOSYS} -DSMTBMC=${GV_SMTBMC}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/formal.cmake)
        set_tests_properties(formal_${tag}_${mode} PROPERTIES LABELS formal TIMEOUT 900)
      endforeach()
    endfunction()
    gv_formal(fifo_sync_fv 16 0 fifo_sync.sv)
    set(GV_FORMAL_PARAMS Ram=1)
    set(GV_FORMAL_TAG fifo_sync_ram_fv)
    gv_formal(fifo_sync_fv 16 0 fifo_sync.sv)
    set(GV_FORMAL_PARAMS Depth=2)  # the shift pair of the low-area core's response queues
    set(GV_FORMAL_TAG fifo_sync_pair_fv)
    gv_formal(fifo_sync_fv 16 0 fifo_sync.sv)
    unset(GV_FORMAL_PARAMS)
    unset(GV_FORMAL_TAG)
    gv_formal(stitch_fv 32 32 stitch.sv)
    gv_formal(affine_fv 8 8 affine.sv patch_mix.sv patch_serial.sv)
    gv_formal(blend_fv 10 10 blend.sv patch_mix.sv patch_serial.sv)
    # The low-area forms: a global beat takes 4 (affine) or 3 (blend) issue clocks and 8 more to the output.
    set(GV_FORMAL_PARAMS Serial=1)
    foreach(k affine blend)
      set(GV_FORMAL_TAG ${k}_serial_fv)
      gv_formal(${k}_fv 16 16 ${k}.sv patch_mix.sv patch_serial.sv)
    endforeach()
    unset(GV_FORMAL_PARAMS)
    unset(GV_FORMAL_TAG)
    gv_formal(idwt_fv 22 22 idwt.sv idwt_serial.sv)
    set(GV_FORMAL_PARAMS Serial=1)  # the low-area form: a 3-sample line's first output at clock 24
    set(GV_FORMAL_TAG idwt_serial_fv)
    gv_formal(idwt_fv 32 32 idwt.sv idwt_serial.sv)
    unset(GV_FORMAL_PARAMS)
    unset(GV_FORMAL_TAG)
    gv_formal(spi_target_fv 22 22 spi_target.sv)  # a read request is first stalled and taken at step 20
  endif()

  # The place-and-route harnesses of scripts/hardware.sh.
  foreach(k idwt stitch affine blend)
    set(helpers)
    if(k STREQUAL "affine" OR k STREQUAL "blend")
      set(helpers ${PROJECT_SOURCE_DIR}/rtl/patch_mix.sv ${PROJECT_SOURCE_DIR}/rtl/patch_serial.sv)
    elseif(k STREQUAL "idwt")
      set(helpers ${PROJECT_SOURCE_DIR}/rtl/idwt_serial.sv)
    endif()
    add_test(NAME ${k}_pnr_lint COMMAND verilator --lint-only -Wall -I${PROJECT_SOURCE_DIR}/rtl --top-module ${k}_pnr
             ${PROJECT_SOURCE_DIR}/rtl/pnr/${k}_pnr.sv ${PROJECT_SOURCE_DIR}/rtl/${k}.sv ${helpers})
    set_tests_properties(${k}_pnr_lint PROPERTIES LABELS lint)
  endforeach()
endif()
