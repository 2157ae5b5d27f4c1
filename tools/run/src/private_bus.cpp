#include "mbc/run/private_bus.h"

#include <fcntl.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "mbc/bus/netns.h"
#include "mbc/run/program.h"

namespace mbc::run {
namespace {

void SetNs(const std::string& path, int type) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  const int rc = setns(fd, type);
  const int err = errno;
  close(fd);
  if (rc != 0) throw std::runtime_error("cannot join " + path + ": " + std::strerror(err));
}

}  // namespace

PrivateBus::PrivateBus(const std::string& name) {
  if (geteuid() == 0) {
    if (RunProgram({"ip", "netns", "add", name}) != 0) {
      throw std::runtime_error("`ip netns add " + name + "` failed (is iproute2 installed?)");
    }
    netns_name_ = name;
    if (RunProgram({"ip", "-n", name, "link", "set", "lo", "up"}) != 0 ||
        RunProgram({"ip", "-n", name, "route", "add", "224.0.0.0/4", "dev", "lo"}) != 0) {
      RunProgram({"ip", "netns", "delete", name});
      throw std::runtime_error("cannot set up loopback multicast in network namespace " + name);
    }
    SetNs("/run/netns/" + name, CLONE_NEWNET);
    id_ = name;
  } else {
    std::string error;
    if (!bus::EnterPrivateNetwork(&error)) {
      throw std::runtime_error("cannot create a private network namespace: " + error);
    }
    id_ = "pid:" + std::to_string(getpid());
  }
  if (!bus::IsLoopbackOnlyNetwork()) {
    throw std::runtime_error("the private bus shows a non-loopback interface");
  }
}

PrivateBus::~PrivateBus() {
  if (!netns_name_.empty()) RunProgram({"ip", "netns", "delete", netns_name_});
}

std::string PrivateBus::AttachHint() const {
  return "attach other tools with --bus " + id_ + " (e.g. `mbc monitor --bus " + id_ +
         "`, `mbc push --bus " + id_ + " ...`)";
}

void AttachToBus(const std::string& id) {
  if (id == "host") return;
  if (id.rfind("pid:", 0) == 0) {
    const std::string pid = id.substr(4);
    SetNs("/proc/" + pid + "/ns/user", CLONE_NEWUSER);
    SetNs("/proc/" + pid + "/ns/net", CLONE_NEWNET);
  } else {
    if (id.find('/') != std::string::npos) throw std::runtime_error("bad bus name: " + id);
    SetNs("/run/netns/" + id, CLONE_NEWNET);
  }
  if (!bus::IsLoopbackOnlyNetwork()) {
    throw std::runtime_error("bus " + id + " is not a loopback-only namespace");
  }
}

}  // namespace mbc::run
