# platform/: the transaction-level model of a playback device (SystemC TLM-2.0), which
# `gv estimate` runs: the firmware on the MCU, the link, the shared memory, the timed core.
add_library(gv_platform STATIC platform.cpp mcu_cost.cpp)
target_link_libraries(gv_platform PUBLIC gv_firmware gv_usb gv_systemc)
target_include_directories(gv_platform PUBLIC ${PROJECT_SOURCE_DIR})
if(GV_BUILD_RTL)  # the verilated fast core as the platform's cycle-accurate core (Device::rtl)
  target_link_libraries(gv_platform PUBLIC gv_core_sim)
  target_compile_definitions(gv_platform PRIVATE GV_PLATFORM_RTL=1)
endif()
