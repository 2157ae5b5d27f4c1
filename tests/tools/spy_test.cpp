// mbc spy: the command line and class path (checked with javap), and the
// plain refusal without a display.
#include "mbc/spy/spy.h"

#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "subprocess.h"

namespace mbc::spy {
namespace {

TEST(Spy, ClassPathHoldsLcmSpyAndTheMbcTypes) {
  std::string cp;
  for (const std::string& jar : SpyClassPath()) {
    EXPECT_TRUE(std::filesystem::exists(jar)) << jar;
    cp += (cp.empty() ? "" : ":") + jar;
  }
  // javap resolves each class on the class path or fails.
  mbc::testing::Subprocess javap({"javap", "-cp", cp, "lcm.spy.Spy", "mbc.lcmt_robot_state",
                                  "mbc.lcmt_controller_status",
                                  "info.monitorenter.gui.chart.Chart2D"});
  EXPECT_EQ(javap.Wait(60), 0) << javap.output();
  EXPECT_NE(javap.output().find("class mbc.lcmt_robot_state"), std::string::npos) << javap.output();
}

TEST(Spy, CommandLine) {
  const std::vector<std::string> cmd = SpyCommandLine("udpm://239.255.76.67:7667?ttl=0");
  ASSERT_GE(cmd.size(), 5u);
  EXPECT_EQ(cmd[1], "-Djava.net.preferIPv4Stack=true");
  EXPECT_EQ(cmd[cmd.size() - 2], "lcm.spy.Spy");
  EXPECT_EQ(cmd.back(), "--lcm-url=udpm://239.255.76.67:7667?ttl=0");
  for (const std::string& a : cmd) EXPECT_EQ(a.find("Xincgc"), std::string::npos);
}

TEST(Spy, HeadlessSaysSoAndExitsTwo) {
  unsetenv("DISPLAY");
  unsetenv("WAYLAND_DISPLAY");
  EXPECT_FALSE(HaveDisplay());
  mbc::testing::Subprocess spy({MBC_CLI, "spy"});
  EXPECT_EQ(spy.Wait(30), 2) << spy.output();
  EXPECT_NE(spy.output().find("no display"), std::string::npos) << spy.output();
  setenv("DISPLAY", ":99", 1);
  EXPECT_TRUE(HaveDisplay());
  unsetenv("DISPLAY");
}

}  // namespace
}  // namespace mbc::spy
