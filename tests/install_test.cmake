# The installed package, used from outside the tree: cmake --install into a fresh prefix, then a
# program (tests/install/) found with find_package(gv) and again with pkg-config decodes every
# conformance vector at every level of detail it has digests for and prints the MD5s of
# tests/vectors; the Python module imports from the prefix and decodes a vector to NumPy; the man
# page and the bash completion are in place and work. Run by ctest as:
# cmake -DBUILD=... -DSRC=... -DWORK=... -DPYTHON=... -DPYDIR=... -DCXX=... -DGENERATOR=... -P this.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
include(${CMAKE_CURRENT_LIST_DIR}/cli_common.cmake)
set(prefix ${WORK}/prefix)

run(0 ${CMAKE_COMMAND} --install ${BUILD} --prefix ${prefix})
foreach(f include/gv/gv.hpp lib/libgv.so lib/cmake/gv/gvConfig.cmake lib/cmake/gv/gvConfigVersion.cmake
          lib/cmake/gv/gvTargets.cmake lib/pkgconfig/gv.pc bin/gv share/man/man1/gv.1
          share/bash-completion/completions/gv ${PYDIR})
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "cmake --install did not install ${f}")
  endif()
endforeach()
file(GLOB sonames ${prefix}/lib/libgv.so.*)
list(LENGTH sonames nso)
if(nso LESS 2)  # libgv.so.MAJOR and libgv.so.MAJOR.MINOR.PATCH
  message(FATAL_ERROR "libgv is not versioned: ${sonames}")
endif()
# The public header stands alone: nothing of gv's internals is installed or included.
file(READ ${prefix}/include/gv/gv.hpp hdr)
if(hdr MATCHES "#include \"")
  message(FATAL_ERROR "gv/gv.hpp includes a project header")
endif()

# The example, by find_package(gv), outside the tree.
run(0 ${CMAKE_COMMAND} -S ${SRC}/tests/install -B ${WORK}/example -G ${GENERATOR} -DCMAKE_PREFIX_PATH=${prefix}
    -DCMAKE_BUILD_TYPE=Release)
run(0 ${CMAKE_COMMAND} --build ${WORK}/example)
# ... and by pkg-config, with a plain compiler command.
execute_process(COMMAND ${CMAKE_COMMAND} -E env PKG_CONFIG_PATH=${prefix}/lib/pkgconfig pkg-config --cflags --libs gv
                RESULT_VARIABLE rc OUTPUT_VARIABLE pc OUTPUT_STRIP_TRAILING_WHITESPACE)
execute_process(COMMAND ${CMAKE_COMMAND} -E env PKG_CONFIG_PATH=${prefix}/lib/pkgconfig pkg-config --variable=libdir gv
                OUTPUT_VARIABLE libdir OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT rc EQUAL 0 OR NOT pc MATCHES "-lgv")
  message(FATAL_ERROR "pkg-config gv: exit ${rc}, '${pc}'")
endif()
separate_arguments(pc_args UNIX_COMMAND "${pc}")
run(0 ${CXX} -O1 -o ${WORK}/decode_md5_pc ${SRC}/tests/install/decode_md5.cpp ${pc_args} -Wl,-rpath,${libdir})

file(GLOB digests ${SRC}/tests/vectors/*.md5)
set(checked 0)
foreach(d ${digests})
  get_filename_component(name ${d} NAME)
  string(REGEX MATCH "^(.*)\\.lod([0-9]+)\\.md5$" m "${name}")
  if(m)
    set(stem ${CMAKE_MATCH_1})
    set(lod ${CMAKE_MATCH_2})
  else()
    string(REGEX REPLACE "\\.md5$" "" stem "${name}")
    set(lod 0)
  endif()
  file(READ ${d} want)
  foreach(prog ${WORK}/example/decode_md5 ${WORK}/decode_md5_pc)
    run(0 ${prog} ${SRC}/tests/vectors/${stem}.gv ${lod})
    if(NOT LAST_OUT STREQUAL want)
      message(FATAL_ERROR "${prog} ${stem}.gv ${lod} printed\n${LAST_OUT}\nthe vector's digests are\n${want}")
    endif()
    math(EXPR checked "${checked} + 1")
  endforeach()
endforeach()
if(checked LESS 10)
  message(FATAL_ERROR "only ${checked} vector decodes checked")
endif()
# A damaged stream: the library recovers and reports it, the program exits 1.
set(good ${SRC}/tests/vectors/gop_ball65_global_dd137.gv)
file(SIZE ${good} size)
math(EXPR mid "${size} / 2")
file(READ ${good} byte OFFSET ${mid} LIMIT 1 HEX)
if(byte STREQUAL "00")
  patch_byte(${good} ${WORK}/bad.gv ${mid} ff)
else()
  patch_byte(${good} ${WORK}/bad.gv ${mid} 00)
endif()
run(1 ${WORK}/example/decode_md5 ${WORK}/bad.gv)
expect_in("${LAST_ERR}" "bad.gv: byte [0-9]+: ")

# Python from the install: import, decode a vector to NumPy, the MD5s of its samples.
file(READ ${SRC}/tests/vectors/gop_ball65_global_dd137.md5 want)
execute_process(
  COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${prefix}/${PYDIR} ${PYTHON} -c
          "import gv, hashlib, sys; assert gv.__file__.startswith('${prefix}'), gv.__file__
print(''.join('%d %s\\n' % (f.display, hashlib.md5(f.samples.astype('<i2').tobytes()).hexdigest()) for f in gv.Reader(sys.argv[1])), end='')"
          ${SRC}/tests/vectors/gop_ball65_global_dd137.gv
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out STREQUAL want)
  message(FATAL_ERROR "python3 -c 'import gv' from the install (exit ${rc}): ${err}\n${out}\nwanted\n${want}")
endif()

# The man page: help2man's, with every verb's options.
file(READ ${prefix}/share/man/man1/gv.1 man)
foreach(p "\\.TH GV" "\\.SS gv decode" "\\.SS gv encode" "\\\\-\\\\-keep\\\\-going|--keep-going" "Exit status")
  expect_in("${man}" "${p}")
endforeach()
run(0 man -l -Tutf8 ${prefix}/share/man/man1/gv.1)
expect_in("${LAST_OUT}" "gv decode")

# The bash completion: verbs, then a verb's options from its help (a script: a command line of
# CMake's would split at the semicolons).
file(WRITE ${WORK}/complete.sh "source /usr/share/bash-completion/bash_completion
source ${prefix}/share/bash-completion/completions/gv
PATH=${prefix}/bin:\$PATH
COMP_WORDS=(gv de); COMP_CWORD=1; COMP_LINE='gv de'; COMP_POINT=5
_gv gv de gv; echo \"verbs: \${COMPREPLY[*]}\"
COMP_WORDS=(gv decode --kee); COMP_CWORD=2; COMP_LINE='gv decode --kee'; COMP_POINT=15
_gv gv --kee decode; echo \"options: \${COMPREPLY[*]}\"
")
run(0 bash ${WORK}/complete.sh)
expect_in("${LAST_OUT}" "verbs: demo decode device\n")
expect_in("${LAST_OUT}" "options: --keep-going\n")
# The web player: its site in share/gv/web, which the installed gv view serves.
if(WEB)
  foreach(f index.html player.js scene.js worker.js gv_web.js gv_web.wasm vendor/three/build/three.module.js
            vendor/spark-md5.min.js)
    if(NOT EXISTS ${prefix}/share/gv/web/${f})
      message(FATAL_ERROR "cmake --install did not install share/gv/web/${f}")
    endif()
  endforeach()
  run(0 ${prefix}/bin/gv view ${SRC}/tests/vectors/p_torus33_local_dd137.gv --port 0 --seconds 0.2)
  expect_in("${LAST_ERR}" "\\(${prefix}/share/gv/web\\)")
  expect_in("${LAST_OUT}" "^http://127.0.0.1:[0-9]+/\\?src=stream/p_torus33_local_dd137.gv
$")
endif()
message(STATUS "install_test: all checks passed")
