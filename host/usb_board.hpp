// gv host: the emulated board. A USB device that libusb finds and talks to as a real one, built
// on umockdev (a testbed with the device in sysfs and a usbdevfs node whose ioctls this class
// answers), whose device side is the real firmware (firmware/device.hpp) over whatever core the
// bus reaches: the verilated RTL core for `gv play --emulated`, the software core in tests. So
// the chain host -> libusb -> usbdevfs -> firmware -> core -> memory is real code but the wire.
//
// The process must run with umockdev's preload library (umockdev-wrapper, or
// LD_PRELOAD=libumockdev-preload.so.0); in_mock_environment() says whether it does. Create the
// board before libusb_init(). The firmware runs on a thread of its own: the thread that answers
// the node's ioctls, which between them moves bulk data between the host's URBs and the device's
// endpoints and runs its main loop.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "firmware/core_driver.hpp"

namespace gv {

class UsbBoard {
 public:
  struct Options {
    uint16_t max_packet = 512;           // bulk wMaxPacketSize: 512 (high speed) or 64 (full speed)
    size_t stream_buffer = 1u << 20;     // the device's longest packet
    size_t reply_buffer = 256u << 10;
  };
  // The board with its device on `core` (which must outlive it), plugged in.
  UsbBoard(const fw::CoreBus& core, const Options& opt);
  explicit UsbBoard(const fw::CoreBus& core) : UsbBoard(core, Options{}) {}
  ~UsbBoard();
  UsbBoard(const UsbBoard&) = delete;
  UsbBoard& operator=(const UsbBoard&) = delete;

  static bool in_mock_environment();
  // The usbdevfs node libusb opens, e.g. /dev/bus/usb/001/002.
  const std::string& devnode() const;
  // The first problem the emulation met with the host's requests ("" if none).
  std::string fault() const;

  // Faults, for tests (thread-safe). Flips a bit of the stream byte at `offset` (counted from
  // the last RESET) on its way to the device (damage in transit).
  void corrupt_stream_byte(uint64_t offset);
  // Completes every bulk URB no sooner than `ms` after it was submitted (a slow board).
  void delay(unsigned ms);
  // Halts the endpoint: its next URB fails with EPIPE (a STALL), and so do the ones after,
  // until the host clears the halt.
  void stall(uint8_t endpoint);
  // Pulls the board out: URBs in flight complete with ESHUTDOWN, every later call on the node
  // fails with ENODEV, and the device leaves sysfs.
  void unplug();
  // Plugs it in again: the same bus address, the device as after power-up (no stream, no
  // claim), the node taking calls again.
  void replug();
  // The board resets by itself (a watchdog, a brown-out): it drops off the bus and comes back
  // `ms` later as after power-up. Returns at once.
  void reset_itself(unsigned ms);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  std::thread resetter_;
};

}  // namespace gv
