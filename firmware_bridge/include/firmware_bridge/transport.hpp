// Frame transport of the host loop: SocketCAN raw sockets (one per bus, non-blocking), or an
// in-memory sink for benchmarks and host tests without CAN. send/receive never allocate.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "firmware_bridge/bridge.hpp"

namespace fb {

class Transport {
 public:
  virtual ~Transport() = default;
  virtual int n_buses() const noexcept = 0;
  // 0 on success, -errno on failure.
  virtual int send(int bus, const CanFrame& f) noexcept = 0;
  // 1: frame in f; 2: bus error in err (error frame); 0: nothing pending; <0: -errno.
  // t_ns is CLOCK_MONOTONIC at reception by the process.
  virtual int receive(int bus, CanFrame& f, int64_t& t_ns, BusError& err) noexcept = 0;
};

// What a socket listens to.
enum class SocketRole {
  kHost,     // feedback + fault reports, error frames
  kDevice,   // everything the host sends
  kSniffer,  // every frame (counting, logging)
};

class SocketCanTransport final : public Transport {
 public:
  SocketCanTransport() = default;
  ~SocketCanTransport() override;
  SocketCanTransport(const SocketCanTransport&) = delete;
  SocketCanTransport& operator=(const SocketCanTransport&) = delete;

  // Opens and binds one raw socket per interface (CAN_RAW_FD_FRAMES where mode is FD). Returns an
  // empty string, or an error naming the interface and the errno text.
  std::string open(const std::vector<std::string>& interfaces, const std::vector<BusMode>& modes, SocketRole role);
  void close() noexcept;

  int n_buses() const noexcept override { return n_; }
  int send(int bus, const CanFrame& f) noexcept override;
  int receive(int bus, CanFrame& f, int64_t& t_ns, BusError& err) noexcept override;
  int fd(int bus) const noexcept { return fd_[size_t(bus)]; }
  // Kernel receive time stamp (SO_TIMESTAMPNS, CLOCK_REALTIME) of the last frame received on bus.
  int64_t kernel_stamp_ns(int bus) const noexcept { return kstamp_[size_t(bus)]; }

 private:
  int n_ = 0;
  std::array<int, kMaxBuses> fd_{};
  std::array<bool, kMaxBuses> fdmode_{};
  std::array<int64_t, kMaxBuses> kstamp_{};
};

// Controller state of a real CAN interface through libsocketcan ("ERROR-ACTIVE", "BUS-OFF", ...),
// or a message saying why it is unavailable (vcan has none).
std::string controller_state(const std::string& interface);

// Stops a real CAN controller, sets its nominal bit rate, restarts it and checks that it is
// ERROR-ACTIVE (libsocketcan). Returns "" or an error naming the interface and the step.
std::string configure_controller(const std::string& interface, uint32_t bitrate);

// Converts between the protocol's frame and the kernel's canfd_frame bytes (72 or 16 bytes).
int to_kernel(const CanFrame& f, void* kernel_frame) noexcept;  // returns the byte count to write
bool from_kernel(const void* kernel_frame, int nbytes, CanFrame& f, BusError& err) noexcept;  // false: error frame

// Sink for benchmarks and socket-free tests: records every frame sent (ring of `capacity`) and
// returns frames queued with inject().
class MemoryTransport final : public Transport {
 public:
  MemoryTransport(int n_buses, size_t capacity);
  int n_buses() const noexcept override { return n_; }
  int send(int bus, const CanFrame& f) noexcept override;
  int receive(int bus, CanFrame& f, int64_t& t_ns, BusError& err) noexcept override;
  // Queue a frame for receive() (bounded; returns false when full).
  bool inject(int bus, const CanFrame& f, int64_t t_ns) noexcept;
  uint64_t sent(int bus) const noexcept { return sent_[size_t(bus)]; }
  const CanFrame& last_sent(int bus) const noexcept { return last_[size_t(bus)]; }

 private:
  struct Rx { CanFrame f; int64_t t; int bus; };
  int n_;
  std::vector<Rx> rx_;
  size_t head_ = 0, tail_ = 0;
  std::array<uint64_t, kMaxBuses> sent_{};
  std::array<CanFrame, kMaxBuses> last_{};
};

}  // namespace fb
