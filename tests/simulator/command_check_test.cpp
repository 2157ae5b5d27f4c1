// What mbc-sim's receive thread makes of the bytes of one MBC_COMMAND or
// MBC_PUSH message: accepted, undecodable, another run's, or non-finite.
#include "mbc/simulator/command_check.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "mbc/lcmt_push_request.hpp"
#include "mbc/lcmt_robot_state.hpp"

namespace mbc::sim {
namespace {

template <class Msg>
std::vector<std::uint8_t> Encode(const Msg& m) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(bytes.data(), 0, static_cast<int>(bytes.size())), static_cast<int>(bytes.size()));
  return bytes;
}

lcmt_joint_command Command(std::int64_t run_id) {
  lcmt_joint_command c{};
  c.run_id = run_id;
  c.seq = 5;
  for (int i = 0; i < 12; ++i) c.tau[i] = 0.5 * i;
  return c;
}

TEST(CheckCommand, Verdicts) {
  lcmt_joint_command out{};
  auto bytes = Encode(Command(7));
  EXPECT_EQ(CheckCommand(bytes.data(), bytes.size(), 7, &out), CommandVerdict::kAccepted);
  EXPECT_EQ(out.seq, 5);
  EXPECT_EQ(out.tau[11], 5.5);
  EXPECT_EQ(CheckCommand(bytes.data(), bytes.size(), 0, &out), CommandVerdict::kAccepted);
  EXPECT_EQ(CheckCommand(bytes.data(), bytes.size(), 8, &out), CommandVerdict::kOtherRun);
  EXPECT_EQ(CheckCommand(bytes.data(), bytes.size() - 1, 7, &out), CommandVerdict::kUndecodable);
  const auto state = Encode(lcmt_robot_state{});
  EXPECT_EQ(CheckCommand(state.data(), state.size(), 7, &out), CommandVerdict::kUndecodable);
  lcmt_joint_command nan = Command(7);
  nan.tau[3] = std::numeric_limits<double>::quiet_NaN();
  bytes = Encode(nan);
  EXPECT_EQ(CheckCommand(bytes.data(), bytes.size(), 7, &out), CommandVerdict::kNonFinite);
  nan.tau[3] = -std::numeric_limits<double>::infinity();
  bytes = Encode(nan);
  EXPECT_EQ(CheckCommand(bytes.data(), bytes.size(), 7, &out), CommandVerdict::kNonFinite);
}

TEST(DecodePush, CopiesTheRequest) {
  lcmt_push_request p{};
  p.run_id = 7;
  p.push_id = 3;
  p.body = "torso";
  p.force[0] = 120;
  p.start_time = -1;
  p.duration = 0.1;
  const auto bytes = Encode(p);
  PushMail mail;
  ASSERT_TRUE(DecodePush(bytes.data(), bytes.size(), &mail));
  EXPECT_STREQ(mail.body, "torso");
  EXPECT_FALSE(mail.body_too_long);
  EXPECT_EQ(mail.force[0], 120);
  EXPECT_EQ(mail.duration, 0.1);
  p.body = std::string(100, 'b');
  const auto long_bytes = Encode(p);
  ASSERT_TRUE(DecodePush(long_bytes.data(), long_bytes.size(), &mail));
  EXPECT_TRUE(mail.body_too_long);
  EXPECT_EQ(std::strlen(mail.body), sizeof(mail.body) - 1);
}

// A body length field of 0 or below made LCM's generated decoder throw
// std::length_error out of mbc-sim's receive handler, which ended the
// simulator, and INT32_MIN overflowed into a copy of 2 GiB past the datagram
// (found by fuzz_command; tests/fuzz/corpus/command/push_*_length_body).
TEST(DecodePush, BodyLengthZeroOrNegativeIsUndecodable) {
  lcmt_push_request p{};
  p.body = "torso";
  std::vector<std::uint8_t> bytes = Encode(p);
  // Fingerprint (8), utime, run_id, push_id (24), then the body's length.
  for (const std::uint32_t length : {0u, 0xffffffffu, 0x80000000u}) {
    for (int i = 0; i < 4; ++i) bytes[32 + i] = static_cast<std::uint8_t>(length >> (24 - 8 * i));
    PushMail mail;
    EXPECT_FALSE(DecodePush(bytes.data(), bytes.size(), &mail)) << length;
  }
}

}  // namespace
}  // namespace mbc::sim
