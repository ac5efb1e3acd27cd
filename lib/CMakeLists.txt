# libgv: the installable library (lib/gv/gv.hpp, its only public header) over the model and the
# host code, with its CMake package (find_package(gv)), pkg-config file, and the install of the
# gv command, its man page (help2man) and bash completion.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

add_library(gv_lib SHARED gv.cpp)
# The static libraries it is made of are position-independent (the freestanding builds are not).
set_target_properties(gv_model gv_model_enc gv_model_vertex gv_host PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(gv::gv ALIAS gv_lib)
set_target_properties(gv_lib PROPERTIES OUTPUT_NAME gv VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON EXPORT_NAME gv)
target_include_directories(gv_lib PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(gv_lib PUBLIC cxx_std_17)
target_compile_definitions(gv_lib PRIVATE GV_VERSION="${PROJECT_VERSION}")
target_link_libraries(gv_lib PRIVATE gv_host)
target_link_options(gv_lib PRIVATE -Wl,--exclude-libs,ALL)  # only GV_API leaves the library
if(NOT GV_SANITIZE)  # the sanitizer runtimes come with the executable
  target_link_options(gv_lib PRIVATE -Wl,--no-undefined)
endif()

install(TARGETS gv_lib EXPORT gvTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES gv/gv.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/gv)
install(EXPORT gvTargets NAMESPACE gv:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gv)
configure_package_config_file(gvConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/gvConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gv)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/gvConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gvConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/gvConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gv)
# The .pc file finds the prefix from its own place, so an install under any --prefix works.
file(RELATIVE_PATH GV_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
configure_file(gv.pc.in ${CMAKE_CURRENT_BINARY_DIR}/gv.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gv.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# The command, its man page (help2man over gv --help and every verb's help) and completion.
install(TARGETS gv RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
find_program(GV_HELP2MAN help2man REQUIRED)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/gv.1
                   COMMAND ${CMAKE_COMMAND} -DGV=$<TARGET_FILE:gv> -DHELP2MAN=${GV_HELP2MAN}
                           -DOUT=${CMAKE_CURRENT_BINARY_DIR}/gv.1 -P ${CMAKE_CURRENT_SOURCE_DIR}/man.cmake
                   DEPENDS gv ${CMAKE_CURRENT_SOURCE_DIR}/man.cmake
                   COMMENT "help2man: gv.1")
add_custom_target(gv_man ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/gv.1)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gv.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES gv.bash-completion DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions RENAME gv)
