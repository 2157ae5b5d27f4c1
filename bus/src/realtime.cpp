#include "mbc/bus/realtime.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sstream>

namespace mbc::bus {

std::string RequestRealtime(int priority, int cpu) {
  std::ostringstream os;
  if (priority > 0) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      os << "mlockall: granted";
    } else {
      os << "mlockall: refused (" << std::strerror(errno)
         << "; needs CAP_IPC_LOCK or a higher memlock limit)";
    }
    sched_param sp{};
    sp.sched_priority = priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc == 0) {
      os << "; SCHED_FIFO " << priority << ": granted";
    } else {
      os << "; SCHED_FIFO " << priority << ": refused (" << std::strerror(rc)
         << "; needs root, CAP_SYS_NICE or an rtprio limit), running SCHED_OTHER";
    }
  } else {
    os << "SCHED_OTHER";
  }
  if (cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    const int prc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    os << "; CPU " << cpu << ": "
       << (prc == 0 ? "pinned" : std::string("refused (") + std::strerror(prc) + ")");
  }
  return os.str();
}

int SetOwnFifoPriority(int priority) {
  int policy = 0;
  sched_param before{};
  if (pthread_getschedparam(pthread_self(), &policy, &before) != 0 || policy != SCHED_FIFO) {
    return 0;
  }
  sched_param sp{};
  sp.sched_priority = priority;
  if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) != 0) return 0;
  return before.sched_priority;
}

bool MayScheduleRealtime(std::string* why_not) {
  int policy = 0;
  sched_param before{};
  pthread_getschedparam(pthread_self(), &policy, &before);
  if (policy == SCHED_FIFO || policy == SCHED_RR) return true;
  sched_param sp{};
  sp.sched_priority = 1;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  if (rc != 0) {
    if (why_not != nullptr) {
      *why_not = std::string(std::strerror(rc)) + ": needs root, CAP_SYS_NICE or an rtprio limit";
    }
    return false;
  }
  pthread_setschedparam(pthread_self(), policy, &before);
  return true;
}

int LoopCpu() {
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  if (n < 2) return -1;
  // The last CPU of this process's allowed set.
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) != 0) return static_cast<int>(n - 1);
  if (CPU_COUNT(&set) < 2) return -1;
  for (int c = CPU_SETSIZE - 1; c >= 0; --c) {
    if (CPU_ISSET(c, &set)) return c;
  }
  return -1;
}

bool LowerOwnPriority(int nice) {
  if (nice <= 0) return true;
  const int policy = sched_getscheduler(0);
  if (policy == SCHED_FIFO || policy == SCHED_RR) return true;
  errno = 0;
  const int now = getpriority(PRIO_PROCESS, 0);
  if (errno != 0) return false;
  return setpriority(PRIO_PROCESS, 0, now + nice) == 0;
}

}  // namespace mbc::bus
