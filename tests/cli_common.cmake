# Helpers of the command-line tests (cli_test.cmake, safety_cli_test.cmake): run a command and
# check its exit status, look for a pattern in its output (or its absence), or a file's absence.
function(run expect_rc)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(LAST_OUT "${out}" PARENT_SCOPE)
  set(LAST_ERR "${err}" PARENT_SCOPE)
  if(NOT "${rc}" STREQUAL "${expect_rc}")
    message(FATAL_ERROR "'${ARGN}' exited ${rc}, expected ${expect_rc}\nstdout: ${out}\nstderr: ${err}")
  endif()
endfunction()

function(expect_in text pattern)
  if(NOT "${text}" MATCHES "${pattern}")
    message(FATAL_ERROR "expected '${pattern}' in: ${text}")
  endif()
endfunction()

function(expect_not_in text pattern)
  if("${text}" MATCHES "${pattern}")
    message(FATAL_ERROR "did not expect '${pattern}' in: ${text}")
  endif()
endfunction()

function(expect_absent path)
  if(EXISTS "${path}")
    message(FATAL_ERROR "${path} should not exist")
  endif()
endfunction()

# Writes `path` as `src` with the byte at `offset` replaced by `hexbyte`.
function(patch_byte src path offset hexbyte)
  file(READ ${src} hex HEX)
  math(EXPR at "${offset} * 2")
  math(EXPR after "${at} + 2")
  string(SUBSTRING "${hex}" 0 ${at} h0)
  string(SUBSTRING "${hex}" ${after} -1 h1)
  file(WRITE ${path}.hex "${h0}${hexbyte}${h1}")
  run(0 xxd -r -p ${path}.hex ${path})
endfunction()
