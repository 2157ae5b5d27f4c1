// Test peer: republishes every message received on MBC_RT_<X> unchanged as
// MBC_ECHO_<X>, until MBC_RT_QUIT arrives or 20 s pass.
#include <chrono>
#include <cstdio>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include "mbc/bus/netns.h"

namespace {
struct Echo {
  lcm::LCM* lcm;
  bool quit = false;
  void Handle(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    const std::string suffix = channel.substr(std::string("MBC_RT_").size());
    if (suffix == "QUIT") {
      quit = true;
      return;
    }
    lcm->publish("MBC_ECHO_" + suffix, rbuf->data, rbuf->data_size);
  }
};
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: lcm_echo LCM_URL\n");
    return 2;
  }
  if (!mbc::bus::IsLoopbackOnlyNetwork()) {
    std::fprintf(stderr, "lcm_echo: refusing to run outside a loopback-only network namespace\n");
    return 3;
  }
  lcm::LCM lcm(argv[1]);
  if (!lcm.good()) return 4;
  Echo echo{&lcm};
  lcm.subscribe("MBC_RT_.*", &Echo::Handle, &echo);
  std::printf("ready\n");
  std::fflush(stdout);
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!echo.quit && std::chrono::steady_clock::now() < end) lcm.handleTimeout(100);
  return echo.quit ? 0 : 5;
}
