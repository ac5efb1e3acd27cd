// gv host: the emulated board (usb_board.hpp).
#include "host/usb_board.hpp"

#include <umockdev.h>
#include <sys/ioctl.h>
#include <linux/usbdevice_fs.h>

#include <atomic>
#include <chrono>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "firmware/device.hpp"

namespace gv {

namespace {

constexpr const char* kDevnode = "/dev/bus/usb/001/002";

// The device and configuration descriptors of docs/usb.md (libusb reads them from sysfs).
std::vector<uint8_t> descriptors(uint16_t max_packet) {
  const uint8_t lo = static_cast<uint8_t>(max_packet), hi = static_cast<uint8_t>(max_packet >> 8);
  return {18, 1, 0x00, 0x02, 0, 0, 0, 64,  // device: USB 2.0, class per interface, EP0 64 bytes
          static_cast<uint8_t>(fw::usb::kVid), static_cast<uint8_t>(fw::usb::kVid >> 8),
          static_cast<uint8_t>(fw::usb::kPid), static_cast<uint8_t>(fw::usb::kPid >> 8),
          0x00, 0x01, 0, 0, 0, 1,
          9, 2, 32, 0, 1, 1, 0, 0x80, 50,  // configuration 1: one interface, bus powered, 100 mA
          9, 4, 0, 0, 2, fw::usb::kInterfaceClass, fw::usb::kInterfaceSubclass, fw::usb::kProtocol, 0,
          7, 5, fw::usb::kEpOut, 2, lo, hi, 0,  // bulk OUT
          7, 5, fw::usb::kEpIn, 2, lo, hi, 0};  // bulk IN
}

// A URB the host submitted: its data as umockdev resolved it (the struct and its buffer).
struct Urb {
  UMockdevIoctlData* urb = nullptr;
  UMockdevIoctlData* buffer = nullptr;  // nullptr for a zero-length buffer
  uint8_t type = 0, endpoint = 0;
  size_t length = 0, done = 0;          // bytes moved so far
  int status = 0;
  gint64 submitted = 0;                 // g_get_monotonic_time() at SUBMITURB
};

}  // namespace

struct UsbBoard::Impl {
  UsbBoard::Options opt;
  std::vector<uint8_t> rx, tx;
  fw::Device dev;
  UMockdevTestbed* testbed = nullptr;
  UMockdevIoctlBase* handler = nullptr;
  GMainContext* ctx = nullptr;
  std::thread thread;
  std::atomic<bool> stop{false};
  std::string devnode = kDevnode;
  mutable std::mutex fault_mu;
  std::string fault;
  // Only the board's thread touches these.
  std::deque<Urb> out, in, reapable;
  UMockdevIoctlClient* claimed_by = nullptr;  // the connection holding interface 0
  bool halted_out = false, halted_in = false;
  uint64_t streamed = 0;                      // stream bytes given to the device since RESET
  // Faults, set from other threads (usb_board.hpp).
  std::atomic<int64_t> corrupt_at{-1};
  std::atomic<unsigned> delay_ms{0};
  std::atomic<int> stall_ep{0};
  std::atomic<bool> unplugged{false};
  std::atomic<bool> replugged{false};  // the board thread resets the device and takes calls again
  std::string desc;                    // the device as umockdev_testbed_add_from_string takes it

  Impl(const fw::CoreBus& core, const UsbBoard::Options& o)
      : opt(o), rx(o.stream_buffer + o.max_packet), tx(o.reply_buffer),
        dev(core, rx.data(), rx.size(), tx.data(), tx.size(), o.max_packet) {}

  // The URB's references (resolve() gives the caller one on each).
  static void release(Urb& u) {
    if (u.buffer) g_object_unref(u.buffer);
    if (u.urb) g_object_unref(u.urb);
    u.buffer = u.urb = nullptr;
  }

  void fail(const std::string& what) {
    std::lock_guard<std::mutex> l(fault_mu);
    if (fault.empty()) fault = what;
  }

  static void set_int(UMockdevIoctlData* d, size_t offset, int v) {
    umockdev_ioctl_data_update(d, offset, reinterpret_cast<guint8*>(&v), sizeof v);
  }
  void finish(Urb u, int status) {
    set_int(u.urb, offsetof(usbdevfs_urb, status), status);
    set_int(u.urb, offsetof(usbdevfs_urb, actual_length), static_cast<int>(u.done));
    reapable.push_back(u);
  }

  // A control URB: the setup packet and the data stage through the device's control().
  void control(Urb u) {
    if (u.length < 8 || !u.buffer) return finish(u, -EINVAL);
    uint8_t* b = u.buffer->data;
    const fw::usb::Setup s{b[0], b[1], static_cast<uint16_t>(b[2] | b[3] << 8), static_cast<uint16_t>(b[4] | b[5] << 8),
                           static_cast<uint16_t>(b[6] | b[7] << 8)};
    if (s.length > u.length - 8) return finish(u, -EINVAL);
    std::vector<uint8_t> data(b + 8, b + 8 + s.length);
    const int n = dev.control(s, data.data(), data.size());
    if (n < 0) return finish(u, -EPIPE);  // STALL
    if (s.request_type == fw::usb::kVendorOut && s.request == fw::usb::kReset) streamed = 0;  // a new stream
    if (s.request_type & 0x80) umockdev_ioctl_data_update(u.buffer, 8, data.data(), n);
    u.done = s.request_type & 0x80 ? static_cast<size_t>(n) : s.length;
    finish(u, 0);
  }

  gboolean ioctl(UMockdevIoctlClient* client) {
    const gulong req = umockdev_ioctl_client_get_request(client);
    UMockdevIoctlData* arg = umockdev_ioctl_client_get_arg(client);
    const size_t size = (req >> _IOC_SIZESHIFT) & ((1u << _IOC_SIZEBITS) - 1);
    GError* err = nullptr;
    UMockdevIoctlData* data = size ? umockdev_ioctl_data_resolve(arg, 0, size, &err) : nullptr;
    if (size && !data) {
      fail(std::string("usbdevfs: cannot read an ioctl argument: ") + (err ? err->message : "?"));
      if (err) g_error_free(err);
      umockdev_ioctl_client_complete(client, -1, EFAULT);
      return TRUE;
    }
    const bool kept = dispatch(client, req, arg, data);  // a submitted URB keeps its data
    if (data && !kept) g_object_unref(data);
    return TRUE;
  }

  bool dispatch(UMockdevIoctlClient* client, gulong req, UMockdevIoctlData* arg, UMockdevIoctlData* data) {
    GError* err = nullptr;
    // On a node whose device is gone every call fails, but URBs completed by the unplug can
    // still be reaped (USBDEVFS_CAP_REAP_AFTER_DISCONNECT).
    if (unplugged && !((req == USBDEVFS_REAPURB || req == USBDEVFS_REAPURBNDELAY) && !reapable.empty())) {
      umockdev_ioctl_client_complete(client, -1, ENODEV);
      return false;
    }
    switch (req) {
      case USBDEVFS_GET_CAPABILITIES: {
        uint32_t caps = USBDEVFS_CAP_ZERO_PACKET | USBDEVFS_CAP_BULK_CONTINUATION | USBDEVFS_CAP_NO_PACKET_SIZE_LIM |
                        USBDEVFS_CAP_REAP_AFTER_DISCONNECT;
        umockdev_ioctl_data_update(data, 0, reinterpret_cast<guint8*>(&caps), sizeof caps);
        umockdev_ioctl_client_complete(client, 0, 0);
        return false;
      }
      case USBDEVFS_CLAIMINTERFACE:
      case USBDEVFS_DISCONNECT_CLAIM:
        if (claimed_by && claimed_by != client) {  // another program holds the interface
          umockdev_ioctl_client_complete(client, -1, EBUSY);
          return false;
        }
        claimed_by = client;
        umockdev_ioctl_client_complete(client, 0, 0);
        return false;
      case USBDEVFS_RELEASEINTERFACE:
        if (claimed_by == client) claimed_by = nullptr;
        umockdev_ioctl_client_complete(client, 0, 0);
        return false;
      case USBDEVFS_CLEAR_HALT: {
        unsigned ep = 0;
        memcpy(&ep, data->data, sizeof ep);
        if (ep == fw::usb::kEpOut) halted_out = false;
        if (ep == fw::usb::kEpIn) halted_in = false;
        umockdev_ioctl_client_complete(client, 0, 0);
        return false;
      }
      case USBDEVFS_SETINTERFACE:
      case USBDEVFS_RESETEP:
      case USBDEVFS_RESET:
        umockdev_ioctl_client_complete(client, 0, 0);
        return false;
      case USBDEVFS_SUBMITURB: {
        const auto* s = reinterpret_cast<const usbdevfs_urb*>(data->data);
        Urb u;
        u.urb = data;
        u.type = s->type;
        u.endpoint = s->endpoint;
        u.length = s->buffer_length > 0 ? static_cast<size_t>(s->buffer_length) : 0;
        if (u.length > 0) {
          u.buffer = umockdev_ioctl_data_resolve(data, offsetof(usbdevfs_urb, buffer), u.length, &err);
          if (!u.buffer) {
            fail("usbdevfs: cannot read a URB's buffer");
            if (err) g_error_free(err);
            umockdev_ioctl_client_complete(client, -1, EFAULT);
            return false;
          }
        }
        u.submitted = g_get_monotonic_time();
        const int stall = stall_ep.exchange(0);  // an injected halt takes the endpoint's next URB
        if (stall == fw::usb::kEpOut) halted_out = true;
        if (stall == fw::usb::kEpIn) halted_in = true;
        if (u.type == USBDEVFS_URB_TYPE_CONTROL && u.endpoint == 0) {
          control(u);
        } else if (u.type == USBDEVFS_URB_TYPE_BULK && u.endpoint == fw::usb::kEpOut) {
          if (halted_out) finish(u, -EPIPE); else out.push_back(u);
        } else if (u.type == USBDEVFS_URB_TYPE_BULK && u.endpoint == fw::usb::kEpIn) {
          if (halted_in) finish(u, -EPIPE); else in.push_back(u);
        } else {
          if (u.buffer) g_object_unref(u.buffer);
          umockdev_ioctl_client_complete(client, -1, EINVAL);  // no such endpoint
          return false;
        }
        umockdev_ioctl_client_complete(client, 0, 0);
        return true;
      }
      case USBDEVFS_REAPURB:
      case USBDEVFS_REAPURBNDELAY: {
        if (reapable.empty()) {
          umockdev_ioctl_client_complete(client, -1, EAGAIN);
          return false;
        }
        Urb u = reapable.front();
        reapable.pop_front();
        umockdev_ioctl_data_set_ptr(data, 0, u.urb);  // the reap's data holds the URB now
        umockdev_ioctl_client_complete(client, 0, 0);
        release(u);
        return false;
      }
      case USBDEVFS_DISCARDURB: {
        gulong target = 0;
        memcpy(&target, arg->data, sizeof target);
        for (auto* q : {&out, &in})
          for (auto it = q->begin(); it != q->end(); ++it)
            if (it->urb->client_addr == target) {
              Urb u = *it;
              q->erase(it);
              finish(u, -ENOENT);
              umockdev_ioctl_client_complete(client, 0, 0);
              return false;
            }
        umockdev_ioctl_client_complete(client, -1, EINVAL);
        return false;
      }
      default:
        umockdev_ioctl_client_complete(client, -1, ENOTTY);
        return false;
    }
  }

  // Between ioctls: the host's OUT data into the device while its endpoint takes packets, the
  // device's main loop, its IN packets into the host's IN URBs. Returns whether anything moved.
  bool pump() {
    if (replugged.exchange(false)) {  // powered up again: a device that knows nothing yet
      uint8_t none[1];
      dev.control(fw::usb::Setup{fw::usb::kVendorOut, fw::usb::kReset, 0, 0, 0}, none, 0);
      streamed = 0;
      claimed_by = nullptr;
      halted_out = halted_in = false;
      unplugged = false;
    }
    if (unplugged) {  // what was in flight completes as the kernel completes it on unplug
      for (auto* q : {&out, &in})
        while (!q->empty()) {
          finish(q->front(), -ESHUTDOWN);
          q->pop_front();
        }
      return false;
    }
    bool moved = false;
    const gint64 young = g_get_monotonic_time() - static_cast<gint64>(delay_ms) * 1000;  // a slow board
    while (!out.empty() && out.front().submitted <= young) {
      Urb& u = out.front();
      while (u.done < u.length && dev.out_ready()) {
        const size_t n = std::min<size_t>(opt.max_packet, u.length - u.done);
        uint8_t p[512];
        memcpy(p, u.buffer->data + u.done, n);
        const int64_t c = corrupt_at;  // damage in transit: one byte of the stream
        if (c >= 0 && static_cast<uint64_t>(c) >= streamed && static_cast<uint64_t>(c) < streamed + n) {
          p[c - static_cast<int64_t>(streamed)] ^= 0x20;
          corrupt_at = -1;
        }
        dev.out(p, n);
        streamed += n;
        u.done += n;
        moved = true;
      }
      if (u.done < u.length) break;
      Urb f = u;
      out.pop_front();
      finish(f, 0);
      moved = true;
    }
    if (dev.poll()) moved = true;  // one stream packet, then the replies it made go out
    uint8_t p[512];
    while (!in.empty() && in.front().submitted <= young) {
      Urb& u = in.front();
      bool end = false;  // a short or zero-length packet ends the transfer
      while (!end && u.length - u.done >= opt.max_packet) {
        const int n = dev.in(p);
        if (n < 0) break;
        if (n > 0) umockdev_ioctl_data_update(u.buffer, u.done, p, n);
        u.done += static_cast<size_t>(n);
        end = n < opt.max_packet;
        moved = true;
      }
      if (!end && u.length - u.done >= opt.max_packet) break;  // room for more: waits for packets
      Urb f = u;
      in.pop_front();
      // A buffer shorter than one packet cannot take the device's packets (babble).
      finish(f, f.length < opt.max_packet ? -EOVERFLOW : 0);
      moved = true;
    }
    return moved;
  }

  void run() {
    g_main_context_push_thread_default(ctx);
    while (!stop) {
      while (g_main_context_iteration(ctx, FALSE)) {
      }
      if (!pump()) g_usleep(200);
    }
    g_main_context_pop_thread_default(ctx);
  }
};

namespace {
gboolean on_ioctl(UMockdevIoctlBase*, UMockdevIoctlClient* client, gpointer self) {
  return static_cast<UsbBoard::Impl*>(self)->ioctl(client);
}
}  // namespace

UsbBoard::UsbBoard(const fw::CoreBus& core, const Options& opt) : impl_(std::make_unique<Impl>(core, opt)) {
  if (!in_mock_environment())
    throw std::runtime_error("the emulated board needs umockdev's preload library: run under umockdev-wrapper");
  Impl& m = *impl_;
  m.testbed = umockdev_testbed_new();
  std::string hex;
  char t[4];
  for (uint8_t c : descriptors(opt.max_packet)) {
    std::snprintf(t, sizeof t, "%02x", c);
    hex += t;
  }
  m.desc = std::string("P: /devices/pci0000:00/usb1/1-1\nN: bus/usb/001/002\n") +
                           "E: SUBSYSTEM=usb\nE: DEVTYPE=usb_device\nE: DEVNAME=" + kDevnode + "\n" +
                           "A: busnum=1\nA: devnum=2\nA: speed=" + (opt.max_packet == 512 ? "480" : "12") +
                           "\nA: bConfigurationValue=1\nA: dev=189:1\nA: idVendor=1209\nA: idProduct=0001\n" +
                           "H: descriptors=" + hex + "\n";
  GError* err = nullptr;
  const std::string& desc = m.desc;
  if (!umockdev_testbed_add_from_string(m.testbed, desc.c_str(), &err)) {
    const std::string why = err ? err->message : "?";
    if (err) g_error_free(err);
    throw std::runtime_error("umockdev: cannot add the board: " + why);
  }
  m.ctx = g_main_context_new();
  g_main_context_push_thread_default(m.ctx);
  m.handler = umockdev_ioctl_base_new();
  g_signal_connect(m.handler, "handle-ioctl", G_CALLBACK(on_ioctl), &m);
  const bool attached = umockdev_testbed_attach_ioctl(m.testbed, kDevnode, m.handler, &err);
  g_main_context_pop_thread_default(m.ctx);
  if (!attached) {
    const std::string why = err ? err->message : "?";
    if (err) g_error_free(err);
    throw std::runtime_error("umockdev: cannot attach the board's usbdevfs node: " + why);
  }
  m.thread = std::thread([&m] { m.run(); });
}

void UsbBoard::reset_itself(unsigned ms) {
  if (resetter_.joinable()) resetter_.join();
  unplug();
  resetter_ = std::thread([this, ms] {
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
    replug();
  });
}

UsbBoard::~UsbBoard() {
  if (resetter_.joinable()) resetter_.join();
  Impl& m = *impl_;
  m.stop = true;
  if (m.thread.joinable()) m.thread.join();
  for (auto* q : {&m.out, &m.in, &m.reapable})
    for (Urb& u : *q) Impl::release(u);
  if (m.testbed) {
    umockdev_testbed_detach_ioctl(m.testbed, kDevnode, nullptr);
    g_object_unref(m.testbed);
  }
  if (m.handler) g_object_unref(m.handler);
  if (m.ctx) g_main_context_unref(m.ctx);
}

// umockdev_in_mock_environment() answers false under umockdev-wrapper here (umockdev 0.17.16),
// so the preload is looked for where the wrapper puts it.
bool UsbBoard::in_mock_environment() {
  const char* p = std::getenv("LD_PRELOAD");
  return p && std::strstr(p, "libumockdev-preload") != nullptr;
}
const std::string& UsbBoard::devnode() const { return impl_->devnode; }
void UsbBoard::corrupt_stream_byte(uint64_t offset) { impl_->corrupt_at = static_cast<int64_t>(offset); }
void UsbBoard::delay(unsigned ms) { impl_->delay_ms = ms; }
void UsbBoard::stall(uint8_t endpoint) { impl_->stall_ep = endpoint; }
void UsbBoard::unplug() {
  impl_->unplugged = true;
  umockdev_testbed_uevent(impl_->testbed, "/sys/devices/pci0000:00/usb1/1-1", "remove");
  umockdev_testbed_remove_device(impl_->testbed, "/sys/devices/pci0000:00/usb1/1-1");
}

void UsbBoard::replug() {
  GError* err = nullptr;
  if (!umockdev_testbed_add_from_string(impl_->testbed, impl_->desc.c_str(), &err)) {
    const std::string why = err ? err->message : "?";
    if (err) g_error_free(err);
    throw std::runtime_error("umockdev: cannot plug the board in again: " + why);
  }
  impl_->replugged = true;
  while (impl_->replugged) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  umockdev_testbed_uevent(impl_->testbed, "/sys/devices/pci0000:00/usb1/1-1", "add");
}

std::string UsbBoard::fault() const {
  std::lock_guard<std::mutex> l(impl_->fault_mu);
  return impl_->fault;
}

}  // namespace gv
