// Creates a virtual CAN interface (vcan) with the CAN FD MTU and brings it up, as `ip link add
// <name> type vcan && ip link set <name> mtu 72 up` would. Needs CAP_NET_ADMIN and the vcan
// module. Used by the QEMU guest tests and by --create-vcan on a robot computer.
#pragma once
#include <string>

namespace fb {
// Returns "" on success (also if the interface already exists), else an error naming the step.
std::string create_vcan(const std::string& name);
}  // namespace fb
