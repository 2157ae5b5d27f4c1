#include "mbc/bus/netns.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <net/route.h>
#include <netinet/in.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>

namespace mbc::bus {
namespace {

std::string Errno(const std::string& what) { return what + ": " + std::strerror(errno); }

bool WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  return static_cast<bool>(out.flush());
}

}  // namespace

bool ConfigureLoopbackMulticast(std::string* error) {
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    *error = Errno("socket");
    return false;
  }
  struct ifreq ifr {};
  std::strncpy(ifr.ifr_name, "lo", IFNAMSIZ - 1);
  bool ok = ioctl(fd, SIOCGIFFLAGS, &ifr) == 0;
  if (ok && (ifr.ifr_flags & IFF_UP) == 0) {
    ifr.ifr_flags |= IFF_UP | IFF_RUNNING;
    ok = ioctl(fd, SIOCSIFFLAGS, &ifr) == 0;
  }
  if (!ok) {
    *error = Errno("bringing up lo");
    close(fd);
    return false;
  }
  // route add -net 224.0.0.0/4 dev lo
  struct rtentry rt {};
  auto* dst = reinterpret_cast<sockaddr_in*>(&rt.rt_dst);
  auto* mask = reinterpret_cast<sockaddr_in*>(&rt.rt_genmask);
  dst->sin_family = AF_INET;
  dst->sin_addr.s_addr = htonl(0xE0000000u);
  mask->sin_family = AF_INET;
  mask->sin_addr.s_addr = htonl(0xF0000000u);
  char dev[] = "lo";
  rt.rt_dev = dev;
  rt.rt_flags = RTF_UP;
  if (ioctl(fd, SIOCADDRT, &rt) != 0 && errno != EEXIST) {
    *error = Errno("adding route 224.0.0.0/4 dev lo");
    close(fd);
    return false;
  }
  close(fd);
  return true;
}

bool EnterPrivateNetwork(std::string* error) {
  if (geteuid() == 0) {
    if (unshare(CLONE_NEWNET) != 0) {
      *error = Errno("unshare(CLONE_NEWNET)");
      return false;
    }
  } else {
    const uid_t uid = geteuid();
    const gid_t gid = getegid();
    if (unshare(CLONE_NEWUSER | CLONE_NEWNET) != 0) {
      *error = Errno("unshare(CLONE_NEWUSER | CLONE_NEWNET)");
      return false;
    }
    if (!WriteFile("/proc/self/setgroups", "deny") ||
        !WriteFile("/proc/self/uid_map", "0 " + std::to_string(uid) + " 1") ||
        !WriteFile("/proc/self/gid_map", "0 " + std::to_string(gid) + " 1")) {
      *error = Errno("writing the user namespace id maps");
      return false;
    }
  }
  if (!ConfigureLoopbackMulticast(error)) return false;
  if (!IsLoopbackOnlyNetwork()) {
    *error = "the new network namespace shows a non-loopback interface";
    return false;
  }
  return true;
}

bool IsLoopbackOnlyNetwork() {
  struct ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return false;
  bool only_loopback = true;
  for (struct ifaddrs* a = list; a != nullptr; a = a->ifa_next) {
    if ((a->ifa_flags & IFF_LOOPBACK) == 0) only_loopback = false;
  }
  freeifaddrs(list);
  // getifaddrs lists interfaces with addresses; also check the kernel's list.
  struct if_nameindex* names = if_nameindex();
  if (names == nullptr) return false;
  for (struct if_nameindex* n = names; n->if_index != 0; ++n) {
    if (std::strcmp(n->if_name, "lo") != 0) only_loopback = false;
  }
  if_freenameindex(names);
  return only_loopback;
}

}  // namespace mbc::bus
