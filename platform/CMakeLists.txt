# platform/: the transaction-level model of a playback device (SystemC TLM-2.0), which
# `gv estimate` runs: the firmware on the MCU, the link, the shared memory, the timed core.
add_library(gv_platform STATIC platform.cpp mcu_cost.cpp)
target_link_libraries(gv_platform PUBLIC gv_firmware gv_usb gv_systemc)
target_include_directories(gv_platform PUBLIC ${PROJECT_SOURCE_DIR})
