// SocketCAN raw sockets and the in-memory transport.
#include <fcntl.h>
#include <libsocketcan.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "firmware_bridge/transport.hpp"

namespace fb {
namespace {
int64_t mono_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
}  // namespace

int to_kernel(const CanFrame& f, void* kernel_frame) noexcept {
  canfd_frame k;
  std::memset(&k, 0, sizeof k);
  k.can_id = f.id & CAN_SFF_MASK;
  k.len = f.len;
  if (f.flags & kFlagFd) {
    k.flags = (f.flags & kFlagBrs) ? CANFD_BRS : 0;
    std::memcpy(k.data, f.data, f.len);
    std::memcpy(kernel_frame, &k, CANFD_MTU);
    return CANFD_MTU;
  }
  std::memcpy(k.data, f.data, f.len > 8 ? 8 : f.len);
  std::memcpy(kernel_frame, &k, CAN_MTU);
  return CAN_MTU;
}

bool from_kernel(const void* kernel_frame, int nbytes, CanFrame& f, BusError& err) noexcept {
  canfd_frame k;
  std::memcpy(&k, kernel_frame, size_t(nbytes) < sizeof k ? size_t(nbytes) : sizeof k);
  if (k.can_id & CAN_ERR_FLAG) {
    err = BusError::kNone;
    if (k.can_id & CAN_ERR_BUSOFF) err = BusError::kBusOff;
    else if ((k.can_id & CAN_ERR_CRTL) && (k.data[1] & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)))
      err = BusError::kErrorPassive;
    else if ((k.can_id & CAN_ERR_CRTL) && (k.data[1] & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)))
      err = BusError::kErrorWarning;
    else if (k.can_id & CAN_ERR_RESTARTED) err = BusError::kRestarted;
    return false;
  }
  f = CanFrame{};
  f.id = k.can_id & CAN_SFF_MASK;
  f.len = k.len > 64 ? 64 : k.len;
  if (nbytes == CANFD_MTU) {
    f.flags = uint8_t(kFlagFd | ((k.flags & CANFD_BRS) ? kFlagBrs : 0));
  } else if (f.len > 8) {
    f.len = 8;
  }
  std::memcpy(f.data, k.data, f.len);
  return true;
}

SocketCanTransport::~SocketCanTransport() { close(); }

void SocketCanTransport::close() noexcept {
  for (int b = 0; b < n_; ++b)
    if (fd_[size_t(b)] >= 0) ::close(fd_[size_t(b)]);
  n_ = 0;
}

std::string SocketCanTransport::open(const std::vector<std::string>& ifaces, const std::vector<BusMode>& modes,
                                     SocketRole role) {
  close();
  if (ifaces.size() > size_t(kMaxBuses)) return "too many interfaces";
  auto fail = [&](const std::string& iface, const char* what) {
    const std::string msg = iface + ": " + what + ": " + std::strerror(errno);
    close();
    return msg;
  };
  for (size_t b = 0; b < ifaces.size(); ++b) {
    const int s = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (s < 0) return fail(ifaces[b], "socket(PF_CAN, SOCK_RAW, CAN_RAW) (no AF_CAN in this kernel?)");
    fd_[b] = s;
    n_ = int(b) + 1;
    fdmode_[b] = modes[b] == BusMode::kFd;
    const int one = 1;
    if (fdmode_[b] && setsockopt(s, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &one, sizeof one) < 0)
      return fail(ifaces[b], "CAN_RAW_FD_FRAMES");
    if (role == SocketRole::kHost) {
      can_filter flt[2] = {{can_id::kFeedback, 0x7C0}, {can_id::kFault, 0x7C0}};
      if (setsockopt(s, SOL_CAN_RAW, CAN_RAW_FILTER, flt, sizeof flt) < 0) return fail(ifaces[b], "CAN_RAW_FILTER");
      const can_err_mask_t em = CAN_ERR_BUSOFF | CAN_ERR_CRTL | CAN_ERR_RESTARTED;
      if (setsockopt(s, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &em, sizeof em) < 0) return fail(ifaces[b], "CAN_RAW_ERR_FILTER");
    } else if (role == SocketRole::kDevice) {
      can_filter flt[3] = {{0x000, 0x7E0}, {can_id::kSetpoint, 0x7C0}, {can_id::kCommand, 0x7C0}};
      if (setsockopt(s, SOL_CAN_RAW, CAN_RAW_FILTER, flt, sizeof flt) < 0) return fail(ifaces[b], "CAN_RAW_FILTER");
    }
    if (setsockopt(s, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one) < 0) return fail(ifaces[b], "SO_TIMESTAMPNS");
    ifreq ifr;
    std::memset(&ifr, 0, sizeof ifr);
    std::strncpy(ifr.ifr_name, ifaces[b].c_str(), IFNAMSIZ - 1);
    if (ioctl(s, SIOCGIFINDEX, &ifr) < 0) return fail(ifaces[b], "no such CAN interface (SIOCGIFINDEX)");
    sockaddr_can addr;
    std::memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) return fail(ifaces[b], "bind");
    if (fcntl(s, F_SETFL, fcntl(s, F_GETFL) | O_NONBLOCK) < 0) return fail(ifaces[b], "O_NONBLOCK");
  }
  return {};
}

int SocketCanTransport::send(int bus, const CanFrame& f) noexcept {
  alignas(8) unsigned char buf[CANFD_MTU];
  const int n = to_kernel(f, buf);
  const ssize_t w = ::write(fd_[size_t(bus)], buf, size_t(n));
  if (w == n) return 0;
  return w < 0 ? -errno : -EIO;
}

int SocketCanTransport::receive(int bus, CanFrame& f, int64_t& t_ns, BusError& err) noexcept {
  alignas(8) unsigned char buf[CANFD_MTU];
  alignas(cmsghdr) unsigned char ctrl[CMSG_SPACE(sizeof(timespec))];
  iovec iov{buf, sizeof buf};
  msghdr msg;
  std::memset(&msg, 0, sizeof msg);
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = ctrl;
  msg.msg_controllen = sizeof ctrl;
  const ssize_t n = ::recvmsg(fd_[size_t(bus)], &msg, MSG_DONTWAIT);
  if (n < 0) return (errno == EAGAIN || errno == EWOULDBLOCK) ? 0 : -errno;
  t_ns = mono_ns();
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c))
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
      timespec ts;
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      kstamp_[size_t(bus)] = int64_t(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
    }
  if (n != CAN_MTU && n != CANFD_MTU) return -EPROTO;
  return from_kernel(buf, int(n), f, err) ? 1 : 2;
}

std::string controller_state(const std::string& iface) {
  int state = 0;
  if (if_nametoindex(iface.c_str()) == 0) return "n/a (no interface " + iface + ")";
  if (can_get_state(iface.c_str(), &state) != 0) return "n/a (libsocketcan: no CAN controller state for " + iface + ")";
  switch (state) {
    case CAN_STATE_ERROR_ACTIVE: return "ERROR-ACTIVE";
    case CAN_STATE_ERROR_WARNING: return "ERROR-WARNING";
    case CAN_STATE_ERROR_PASSIVE: return "ERROR-PASSIVE";
    case CAN_STATE_BUS_OFF: return "BUS-OFF";
    case CAN_STATE_STOPPED: return "STOPPED";
    case CAN_STATE_SLEEPING: return "SLEEPING";
    default: return "state " + std::to_string(state);
  }
}

std::string configure_controller(const std::string& iface, uint32_t bitrate) {
  if (if_nametoindex(iface.c_str()) == 0) return iface + ": no such interface";
  can_do_stop(iface.c_str());
  if (can_set_bitrate(iface.c_str(), bitrate) != 0) return iface + ": can_set_bitrate failed";
  if (can_do_start(iface.c_str()) != 0) return iface + ": can_do_start failed";
  const std::string st = controller_state(iface);
  if (st != "ERROR-ACTIVE") return iface + ": controller state " + st + " after start";
  return {};
}

MemoryTransport::MemoryTransport(int n_buses, size_t capacity) : n_(n_buses), rx_(capacity) {}

int MemoryTransport::send(int bus, const CanFrame& f) noexcept {
  ++sent_[size_t(bus)];
  last_[size_t(bus)] = f;
  return 0;
}

bool MemoryTransport::inject(int bus, const CanFrame& f, int64_t t_ns) noexcept {
  if (head_ - tail_ == rx_.size()) return false;
  rx_[head_ % rx_.size()] = Rx{f, t_ns, bus};
  ++head_;
  return true;
}

int MemoryTransport::receive(int bus, CanFrame& f, int64_t& t_ns, BusError&) noexcept {
  // Frames are delivered in injection order; a frame for another bus blocks this bus until read.
  if (tail_ == head_) return 0;
  const Rx& r = rx_[tail_ % rx_.size()];
  if (r.bus != bus) return 0;
  f = r.f;
  t_ns = r.t;
  ++tail_;
  return 1;
}

}  // namespace fb
