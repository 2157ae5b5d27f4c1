// GoogleTest main for tests that open LCM sockets: the whole test process
// (and every process it starts) lives in a private loopback-only network
// namespace, entered before any thread exists.
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "mbc/bus/netns.h"

int main(int argc, char** argv) {
  std::string error;
  if (!mbc::bus::EnterPrivateNetwork(&error)) {
    std::fprintf(stderr, "cannot enter a private network namespace: %s\n", error.c_str());
    return 1;
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
