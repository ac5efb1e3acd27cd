# The firmware: the decoder core's driver, built like the model's decoder (no exceptions or RTTI).
# gv_firmware_freestanding builds it -ffreestanding for tests/freestanding_check.cmake.
add_library(gv_firmware STATIC core_driver.cpp)
target_link_libraries(gv_firmware PUBLIC gv_model)
target_compile_options(gv_firmware PRIVATE -fno-exceptions -fno-rtti)

add_library(gv_firmware_freestanding OBJECT core_driver.cpp)
target_include_directories(gv_firmware_freestanding PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(gv_firmware_freestanding PRIVATE -ffreestanding -fno-exceptions -fno-rtti
  -fno-threadsafe-statics -fno-asynchronous-unwind-tables -Os)
if(GV_SANITIZE)  # the freestanding check counts every external symbol: no sanitizer runtime here
  target_compile_options(gv_firmware_freestanding PRIVATE -fno-sanitize=all)
endif()
