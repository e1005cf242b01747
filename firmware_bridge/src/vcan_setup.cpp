#include "firmware_bridge/vcan_setup.hpp"

#include <linux/can.h>
#include <linux/if_link.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace fb {
namespace {

struct NlReq {
  nlmsghdr nh;
  ifinfomsg ifi;
  char buf[256];
};

rtattr* add_attr(NlReq& r, unsigned short type, const void* data, size_t len) {
  rtattr* a = reinterpret_cast<rtattr*>(reinterpret_cast<char*>(&r) + NLMSG_ALIGN(r.nh.nlmsg_len));
  a->rta_type = type;
  a->rta_len = static_cast<unsigned short>(RTA_LENGTH(len));
  if (len) std::memcpy(RTA_DATA(a), data, len);
  r.nh.nlmsg_len = NLMSG_ALIGN(r.nh.nlmsg_len) + RTA_ALIGN(a->rta_len);
  return a;
}

std::string err(const std::string& name, const char* what, int e) {
  return name + ": " + what + ": " + std::strerror(e);
}

}  // namespace

std::string create_vcan(const std::string& name) {
  if (if_nametoindex(name.c_str()) == 0) {
    const int s = socket(AF_NETLINK, SOCK_RAW, NETLINK_ROUTE);
    if (s < 0) return err(name, "netlink socket", errno);
    NlReq r;
    std::memset(&r, 0, sizeof r);
    r.nh.nlmsg_len = NLMSG_LENGTH(sizeof(ifinfomsg));
    r.nh.nlmsg_type = RTM_NEWLINK;
    r.nh.nlmsg_flags = NLM_F_REQUEST | NLM_F_CREATE | NLM_F_EXCL | NLM_F_ACK;
    r.ifi.ifi_family = AF_UNSPEC;
    add_attr(r, IFLA_IFNAME, name.c_str(), name.size() + 1);
    rtattr* info = add_attr(r, IFLA_LINKINFO, nullptr, 0);
    add_attr(r, IFLA_INFO_KIND, "vcan", 4);
    info->rta_len = static_cast<unsigned short>(reinterpret_cast<char*>(&r) + r.nh.nlmsg_len - reinterpret_cast<char*>(info));
    if (send(s, &r, r.nh.nlmsg_len, 0) < 0) {
      const int e = errno;
      close(s);
      return err(name, "RTM_NEWLINK send", e);
    }
    char ack[512];
    const ssize_t n = recv(s, ack, sizeof ack, 0);
    const int e = errno;
    close(s);
    if (n < 0) return err(name, "RTM_NEWLINK ack", e);
    const nlmsghdr* h = reinterpret_cast<const nlmsghdr*>(ack);
    if (h->nlmsg_type == NLMSG_ERROR) {
      const nlmsgerr* ne = reinterpret_cast<const nlmsgerr*>(NLMSG_DATA(h));
      if (ne->error != 0) return err(name, "RTM_NEWLINK type vcan (is the vcan module loaded?)", -ne->error);
    }
  }
  const int s = socket(AF_INET, SOCK_DGRAM, 0);
  int fd = s >= 0 ? s : socket(AF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return err(name, "ioctl socket", errno);
  ifreq ifr;
  std::memset(&ifr, 0, sizeof ifr);
  std::strncpy(ifr.ifr_name, name.c_str(), IFNAMSIZ - 1);
  ifr.ifr_mtu = CANFD_MTU;
  if (ioctl(fd, SIOCSIFMTU, &ifr) < 0 && errno != EBUSY) {
    const int e = errno;
    close(fd);
    return err(name, "SIOCSIFMTU 72", e);
  }
  if (ioctl(fd, SIOCGIFFLAGS, &ifr) < 0) {
    const int e = errno;
    close(fd);
    return err(name, "SIOCGIFFLAGS", e);
  }
  ifr.ifr_flags |= IFF_UP;
  const int rc = ioctl(fd, SIOCSIFFLAGS, &ifr);
  const int e = errno;
  close(fd);
  return rc < 0 ? err(name, "SIOCSIFFLAGS up", e) : std::string();
}

}  // namespace fb
