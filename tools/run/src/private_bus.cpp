#include "mbc/run/private_bus.h"

#include <dirent.h>
#include <fcntl.h>
#include <sched.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

#include "mbc/bus/netns.h"
#include "mbc/process/spawn.h"

namespace mbc::run {
namespace {

/// `ip ARGS`; its exit status, 127 when ip cannot be started (iproute2 missing).
int Ip(std::vector<std::string> args) {
  args.insert(args.begin(), "ip");
  try {
    return process::Run(args);
  } catch (const process::SpawnError&) {
    return 127;
  }
}

void SetNs(const std::string& path, int type) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  const int rc = setns(fd, type);
  const int err = errno;
  close(fd);
  if (rc != 0) throw std::runtime_error("cannot join " + path + ": " + std::strerror(err));
}

/// flock on /run/mbc-bus.lock for the lifetime of the object (none when it
/// cannot be opened: the sweep is then skipped, creation goes on).
class BusLock {
 public:
  BusLock() {
    fd_ = open("/run/mbc-bus.lock", O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ >= 0 && flock(fd_, LOCK_EX) != 0) {
      close(fd_);
      fd_ = -1;
    }
  }
  ~BusLock() {
    if (fd_ >= 0) close(fd_);  // releases the lock
  }
  BusLock(const BusLock&) = delete;
  BusLock& operator=(const BusLock&) = delete;
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

bool IsNumber(const char* s) {
  if (*s == '\0') return false;
  for (; *s != '\0'; ++s) {
    if (*s < '0' || *s > '9') return false;
  }
  return true;
}

/// The network namespaces (device, inode) of every thread of every process.
std::set<std::pair<dev_t, ino_t>> NamespacesInUse() {
  std::set<std::pair<dev_t, ino_t>> used;
  DIR* proc = opendir("/proc");
  if (proc == nullptr) return used;
  while (const dirent* p = readdir(proc)) {
    if (!IsNumber(p->d_name)) continue;
    const std::string tasks = std::string("/proc/") + p->d_name + "/task";
    DIR* task = opendir(tasks.c_str());
    if (task == nullptr) continue;  // the process ended meanwhile
    while (const dirent* t = readdir(task)) {
      if (!IsNumber(t->d_name)) continue;
      struct stat st {};
      if (stat((tasks + "/" + t->d_name + "/ns/net").c_str(), &st) == 0) {
        used.insert({st.st_dev, st.st_ino});
      }
    }
    closedir(task);
  }
  closedir(proc);
  return used;
}

std::vector<std::string> RemoveStaleBusesLocked(const std::string& prefix) {
  std::vector<std::string> removed;
  DIR* dir = opendir("/run/netns");
  if (dir == nullptr) return removed;
  std::vector<std::string> candidates;
  while (const dirent* e = readdir(dir)) {
    const std::string name = e->d_name;
    if (name.compare(0, prefix.size(), prefix) == 0) candidates.push_back(name);
  }
  closedir(dir);
  if (candidates.empty()) return removed;
  const std::set<std::pair<dev_t, ino_t>> used = NamespacesInUse();
  for (const std::string& name : candidates) {
    struct stat st {};
    if (stat(("/run/netns/" + name).c_str(), &st) != 0) continue;
    if (used.count({st.st_dev, st.st_ino}) != 0) continue;
    if (Ip({"netns", "delete", name}) == 0) removed.push_back(name);
  }
  return removed;
}

}  // namespace

std::vector<std::string> RemoveStaleBuses(const std::string& prefix) {
  if (geteuid() != 0) return {};
  BusLock lock;
  if (!lock.held()) return {};
  return RemoveStaleBusesLocked(prefix);
}

PrivateBus::PrivateBus(const std::string& name) {
  if (geteuid() == 0) {
    BusLock lock;  // until this process is in the namespace (RemoveStaleBuses)
    if (Ip({"netns", "add", name}) != 0) {
      throw std::runtime_error("`ip netns add " + name + "` failed (is iproute2 installed?)");
    }
    netns_name_ = name;
    if (Ip({"-n", name, "link", "set", "lo", "up"}) != 0 ||
        Ip({"-n", name, "route", "add", "224.0.0.0/4", "dev", "lo"}) != 0) {
      Ip({"netns", "delete", name});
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
  if (!netns_name_.empty()) Ip({"netns", "delete", netns_name_});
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
