# Host side: the encoder, synthetic content, file I/O and the gv command line.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenSSL REQUIRED)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 2 REQUIRED)
find_package(meshoptimizer REQUIRED)  # EXT_meshopt_compression input (gltfpack -c), host/gltf.cpp

add_library(gv_host STATIC frame.cpp synth.cpp encoder.cpp io.cpp mesh.cpp cut.cpp param.cpp gim.cpp metric.cpp prepare.cpp gltf.cpp decode.cpp export.cpp vertices.cpp)
find_path(KLU_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(KLU_LIBRARY klu REQUIRED)
target_include_directories(gv_host PRIVATE ${KLU_INCLUDE_DIR})
target_link_libraries(gv_host PRIVATE ${KLU_LIBRARY} meshoptimizer::meshoptimizer)
# TinyGLTF comes before the model's mesh layer: Debian's libdraco.a carries its own build of
# tinygltf (no file-system callbacks), which the linker would otherwise take for our glTF calls.
target_link_libraries(gv_host PUBLIC TinyGLTF::TinyGLTF gv_model_enc gv_model_vertex gv_fast Eigen3::Eigen OpenSSL::Crypto PNG::PNG Threads::Threads nlohmann_json::nlohmann_json)

# The USB transport to a board (libusb) and the emulated board (umockdev, the firmware's device).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
pkg_check_modules(UMOCKDEV REQUIRED IMPORTED_TARGET umockdev-1.0)
add_library(gv_usb STATIC usb.cpp usb_board.cpp)
target_link_libraries(gv_usb PUBLIC gv_firmware PkgConfig::LIBUSB PkgConfig::UMOCKDEV Threads::Threads)

# gv view's web server (cpp-httplib); the site it serves is built by web/ into build/web/site.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_executable(gv gv.cpp view.cpp)
target_link_libraries(gv PRIVATE gv_host gv_usb gv_platform CLI11::CLI11 PkgConfig::HTTPLIB)
target_compile_definitions(gv PRIVATE GV_SITE_DIR="${CMAKE_BINARY_DIR}/web/site")
target_compile_definitions(gv PRIVATE GV_VERSION="${PROJECT_VERSION}")
if(GV_BUILD_RTL)
  target_link_libraries(gv PRIVATE gv_core_sim)
  target_compile_definitions(gv PRIVATE GV_HAVE_RTL=1)
endif()
