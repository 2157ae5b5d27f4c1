// CheckLogGaps on logs written here with known holes.
#include "mbc/record/log_gaps.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "log_test_util.h"
#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_robot_state.hpp"
#include "mbc/lcmt_text_status.hpp"

namespace mbc::record {
namespace {

std::string TempLog(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("mbc_" + name + "_" + std::to_string(getpid()) + ".lcm"))
      .string();
}

TEST(LogGaps, CountsMissingSequenceNumbersPerChannel) {
  const std::string path = TempLog("gaps");
  {
    mbc::testing::LogWriter w(path);
    lcmt_text_status text{};
    text.source = "test";
    w.Write("MBC_SIM_STATUS", 0, text);  // no seq: not reported
    for (int k = 0; k < 100; ++k) {
      lcmt_robot_state s{};
      s.run_id = 7;
      s.seq = k;
      if (k != 10 && k != 11 && k != 50) w.Write("MBC_STATE", 1000 * k, s);
      lcmt_joint_command c{};
      c.run_id = 7;
      c.seq = k;
      w.Write("MBC_COMMAND", 1000 * k + 100, c);
      if (k == 60) w.Write("MBC_COMMAND", 1000 * k + 200, c);  // a copy
      if (k == 70) {  // out of order: an older seq after this one
        c.seq = 65;
        w.Write("MBC_COMMAND", 1000 * k + 200, c);
      }
    }
    const std::uint8_t garbage[5] = {1, 2, 3, 4, 5};
    w.Raw("MBC_STATE", 200000, garbage, sizeof(garbage));
    // A second run starts its own count at 0 without a gap.
    for (int k = 0; k < 5; ++k) {
      lcmt_robot_state s{};
      s.run_id = 8;
      s.seq = k;
      w.Write("MBC_STATE", 300000 + 1000 * k, s);
    }
  }
  const LogGapReport r = CheckLogGaps(path);
  EXPECT_EQ(r.events, 1 + 97 + 102 + 1 + 5);
  ASSERT_EQ(r.channels.size(), 2u);
  const ChannelSequence& st = r.channels.at("MBC_STATE");
  EXPECT_EQ(st.type, "mbc.lcmt_robot_state");
  EXPECT_EQ(st.count, 97 + 5);
  EXPECT_EQ(st.first_seq, 0);
  EXPECT_EQ(st.last_seq, 4);
  EXPECT_EQ(st.gaps, 2);
  EXPECT_EQ(st.missing, 3);
  EXPECT_EQ(st.out_of_order, 0);
  EXPECT_EQ(st.decode_errors, 1);
  EXPECT_EQ(st.runs, 2);
  const ChannelSequence& cmd = r.channels.at("MBC_COMMAND");
  EXPECT_EQ(cmd.count, 102);
  EXPECT_EQ(cmd.first_seq, 0);
  EXPECT_EQ(cmd.last_seq, 99);
  EXPECT_EQ(cmd.missing, 0);
  EXPECT_EQ(cmd.out_of_order, 1);
  EXPECT_EQ(cmd.copies, 1);
  EXPECT_EQ(st.copies, 0);
  EXPECT_FALSE(r.complete());
  EXPECT_NE(FormatGapReport(r).find("3 missing"), std::string::npos);
  std::filesystem::remove(path);
}

TEST(LogGaps, CompleteLogAndMissingFile) {
  const std::string path = TempLog("complete");
  {
    // The fault injector's output loses messages on purpose: reported, not counted.
    mbc::testing::LogWriter w(path);
    for (int k = 5; k < 1005; ++k) {
      lcmt_robot_state s{};
      s.seq = k;
      w.Write("MBC_STATE", 1000 * k, s);
      // The simulator's copy of a state whose answer it did not get: no loss.
      if (k == 500) w.Write("MBC_STATE", 1000 * k + 5, s);
      if (k % 10 != 0) w.Write("MBC_STATE_FAULTED", 1000 * k + 10, s);
    }
  }
  const LogGapReport r = CheckLogGaps(path);
  EXPECT_TRUE(r.complete());
  EXPECT_EQ(r.channels.at("MBC_STATE").copies, 1);
  EXPECT_EQ(r.channels.at("MBC_STATE_FAULTED").missing, 100);
  EXPECT_NE(FormatGapReport(r).find("the fault injector's output: not counted"), std::string::npos);
  EXPECT_EQ(r.channels.at("MBC_STATE").count, 1001);
  EXPECT_EQ(r.channels.at("MBC_STATE").first_seq, 5);
  EXPECT_EQ(r.channels.at("MBC_STATE").last_seq, 1004);
  std::filesystem::remove(path);
  EXPECT_THROW(CheckLogGaps(path), std::runtime_error);
}

}  // namespace
}  // namespace mbc::record
