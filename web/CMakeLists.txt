# The web player (docs/web.md). This file is read twice:
# - from the top-level build (add_subdirectory): gv_web_decoder, the C interface of decoder.hpp
#   built natively (its tests and bench/web_bench use it), and, when emscripten is installed, an
#   external project that configures this same folder with emscripten's toolchain;
# - as that external project: the model and decoder.cpp compiled to WebAssembly (gv_web.js and
#   gv_web.wasm), and the site assembled beside them from this folder's pages and the libraries
#   npm installed into web/node_modules (three, spark-md5), so the page needs no network.
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.25)
  project(gv_web LANGUAGES C CXX)
  if(NOT EMSCRIPTEN)
    message(FATAL_ERROR "web/ on its own is the WebAssembly build: configure it with emcmake (the top-level build does)")
  endif()
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  add_compile_options(-Wall -Wextra -Wpedantic -O3)
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../model ${CMAKE_BINARY_DIR}/model)

  set(GV_SITE_DIR "${CMAKE_BINARY_DIR}/site" CACHE PATH "Where the site is assembled")
  add_executable(gv_web decoder.cpp)
  target_link_libraries(gv_web PRIVATE gv_model)
  target_include_directories(gv_web PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_compile_options(gv_web PRIVATE -fno-exceptions -fno-rtti)
  target_link_options(gv_web PRIVATE -O3 -fno-exceptions -sMODULARIZE=1 -sEXPORT_NAME=createGvDecoder
    -sALLOW_MEMORY_GROWTH=1 -sMAXIMUM_MEMORY=2147483648 -sENVIRONMENT=worker,node -sFILESYSTEM=0
    "-sEXPORTED_RUNTIME_METHODS=['UTF8ToString']")
  set_target_properties(gv_web PROPERTIES SUFFIX ".js" RUNTIME_OUTPUT_DIRECTORY ${GV_SITE_DIR})

  # The pages, and the vendored libraries at the paths the import map of index.html names.
  set(npm ${CMAKE_CURRENT_SOURCE_DIR}/node_modules)
  if(NOT EXISTS ${npm}/three/build/three.module.js OR NOT EXISTS ${npm}/spark-md5/spark-md5.min.js)
    message(FATAL_ERROR "web/node_modules lacks three or spark-md5: run `npm ci --prefix web` (scripts/setup.sh does)")
  endif()
  set(site_files)
  foreach(f index.html player.js scene.js worker.js style.css reference.html)
    list(APPEND site_files ${CMAKE_CURRENT_SOURCE_DIR}/${f}=${f})
  endforeach()
  foreach(f build/three.module.js build/three.core.js examples/jsm/controls/OrbitControls.js
            examples/jsm/loaders/GLTFLoader.js examples/jsm/utils/BufferGeometryUtils.js
            examples/jsm/utils/SkeletonUtils.js LICENSE)
    list(APPEND site_files ${npm}/three/${f}=vendor/three/${f})
  endforeach()
  list(APPEND site_files ${npm}/spark-md5/spark-md5.min.js=vendor/spark-md5.min.js
                         ${npm}/spark-md5/LICENSE=vendor/spark-md5.LICENSE)
  set(outputs)
  foreach(pair ${site_files})
    string(REPLACE "=" ";" pair ${pair})
    list(GET pair 0 src)
    list(GET pair 1 dst)
    add_custom_command(OUTPUT ${GV_SITE_DIR}/${dst} DEPENDS ${src}
                       COMMAND ${CMAKE_COMMAND} -E copy ${src} ${GV_SITE_DIR}/${dst} VERBATIM)
    list(APPEND outputs ${GV_SITE_DIR}/${dst})
  endforeach()
  add_custom_target(gv_site ALL DEPENDS ${outputs})
  return()
endif()

add_library(gv_web_decoder STATIC decoder.cpp)
target_link_libraries(gv_web_decoder PUBLIC gv_model)
target_include_directories(gv_web_decoder PUBLIC ${PROJECT_SOURCE_DIR})

# The WebAssembly build, by emscripten's own CMake toolchain, into build/web/site. Not in the
# sanitizer build (emscripten has its own sanitizers; the native decoder is sanitized there).
find_program(GV_EMCMAKE emcmake)
if(GV_WEB AND NOT GV_SANITIZE)
  if(NOT GV_EMCMAKE)
    message(FATAL_ERROR "GV_WEB needs emscripten (apt-get install emscripten, or scripts/setup.sh); "
                        "configure with -DGV_WEB=OFF to build without the web player")
  endif()
  include(ExternalProject)
  # emscripten's JavaScript tools require Debian's node modules (node-acorn), which a Node.js not
  # from Debian does not look for.
  set(emenv ${CMAKE_COMMAND} -E env NODE_PATH=/usr/share/nodejs)
  set(GV_SITE_DIR ${CMAKE_CURRENT_BINARY_DIR}/site PARENT_SCOPE)
  ExternalProject_Add(gv_wasm
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}
    BINARY_DIR ${CMAKE_CURRENT_BINARY_DIR}/wasm
    TMP_DIR ${CMAKE_CURRENT_BINARY_DIR}/wasm-tmp
    CONFIGURE_COMMAND ${emenv} ${GV_EMCMAKE} ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR} -B <BINARY_DIR> -G ${CMAKE_GENERATOR}
                      -DCMAKE_BUILD_TYPE=Release -DCMAKE_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
                      -DGV_SITE_DIR=${CMAKE_CURRENT_BINARY_DIR}/site
    BUILD_COMMAND ${emenv} ${CMAKE_COMMAND} --build <BINARY_DIR>
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON
    USES_TERMINAL_BUILD ON)
  include(GNUInstallDirs)
  install(DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/site/ DESTINATION ${CMAKE_INSTALL_DATADIR}/gv/web)
endif()
