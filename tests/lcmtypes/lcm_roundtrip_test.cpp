// Every message type encodes and decodes with its values preserved, and a
// decoder rejects bytes of another type.
#include <gtest/gtest.h>

#include "mbc/bus/inbox.h"
#include "message_fill.h"

namespace mbc::testing {
namespace {

template <class Msg>
class RoundTripTest : public ::testing::Test {};

using AllTypes = ::testing::Types<lcmt_robot_state, lcmt_joint_command, lcmt_push_request,
                                  lcmt_controller_status, lcmt_sim_truth, lcmt_sensors,
                                  lcmt_estimate, lcmt_text_status>;
TYPED_TEST_SUITE(RoundTripTest, AllTypes);

TYPED_TEST(RoundTripTest, EncodeDecodePreservesValues) {
  for (std::uint32_t seed = 1; seed <= 50; ++seed) {
    Filler filler(seed);
    TypeParam original{};
    filler.Fill(original);
    const std::vector<std::uint8_t> bytes = Encode(original);
    TypeParam decoded{};
    ASSERT_TRUE(bus::DecodeExact(bytes.data(), bytes.size(), &decoded));
    // Encoding is field by field, so equal bytes mean equal fields.
    EXPECT_EQ(Encode(decoded), bytes) << "seed " << seed;
    EXPECT_EQ(decoded.utime, original.utime);
  }
}

TYPED_TEST(RoundTripTest, TruncatedMessageRejected) {
  Filler filler(7);
  TypeParam original{};
  filler.Fill(original);
  const std::vector<std::uint8_t> bytes = Encode(original);
  TypeParam decoded{};
  EXPECT_FALSE(bus::DecodeExact(bytes.data(), bytes.size() - 1, &decoded));
  EXPECT_FALSE(bus::DecodeExact(bytes.data(), 4, &decoded));
}

TEST(RoundTripTest, StateFieldsSurviveExactly) {
  lcmt_robot_state s{};
  s.utime = 123456789;
  s.seq = 42;
  for (int i = 0; i < 19; ++i) s.q[i] = 0.1 * i - 0.5;
  for (int i = 0; i < 18; ++i) s.v[i] = -0.03 * i;
  s.foot_contact[1] = true;
  const auto bytes = Encode(s);
  lcmt_robot_state d{};
  ASSERT_TRUE(bus::DecodeExact(bytes.data(), bytes.size(), &d));
  EXPECT_EQ(d.utime, 123456789);
  EXPECT_EQ(d.seq, 42);
  for (int i = 0; i < 19; ++i) EXPECT_EQ(d.q[i], 0.1 * i - 0.5);
  for (int i = 0; i < 18; ++i) EXPECT_EQ(d.v[i], -0.03 * i);
  EXPECT_FALSE(d.foot_contact[0]);
  EXPECT_TRUE(d.foot_contact[1]);
}

TEST(RoundTripTest, WrongTypeRejectedByFingerprint) {
  Filler filler(3);
  lcmt_joint_command command{};
  filler.Fill(command);
  const auto bytes = Encode(command);
  lcmt_robot_state state{};
  EXPECT_FALSE(bus::DecodeExact(bytes.data(), bytes.size(), &state));
  lcmt_text_status text{};
  EXPECT_FALSE(bus::DecodeExact(bytes.data(), bytes.size(), &text));
}

TEST(RoundTripTest, HighRateTypesAreTriviallyCopyable) {
  // The lock-free inbox requires it; strings would allocate on decode.
  EXPECT_TRUE(std::is_trivially_copyable_v<lcmt_robot_state>);
  EXPECT_TRUE(std::is_trivially_copyable_v<lcmt_joint_command>);
  EXPECT_TRUE(std::is_trivially_copyable_v<lcmt_controller_status>);
  EXPECT_TRUE(std::is_trivially_copyable_v<lcmt_sim_truth>);
}

// A string length field of 0 or below made LCM's generated decoder throw
// std::length_error out of the receive handler, and INT32_MIN overflowed into
// a copy of 2 GiB past the datagram (found by fuzz_command on MBC_PUSH): any
// process decoding text on the bus could be stopped by one datagram.
// lcmtypes/guard_string_lengths.cmake makes it one more malformed message.
TEST(RoundTripTest, StringLengthZeroOrNegativeRejected) {
  lcmt_text_status text{};
  text.source = "mbc-sim";
  text.text = "started";
  std::vector<std::uint8_t> bytes = Encode(text);
  lcmt_text_status decoded{};
  ASSERT_TRUE(bus::DecodeExact(bytes.data(), bytes.size(), &decoded));
  // Fingerprint (8), utime (8), run_id (8), then source's length (big-endian int32).
  for (const std::uint32_t length : {0u, 0xffffffffu, 0x80000000u}) {
    for (int i = 0; i < 4; ++i) bytes[24 + i] = static_cast<std::uint8_t>(length >> (24 - 8 * i));
    EXPECT_FALSE(bus::DecodeExact(bytes.data(), bytes.size(), &decoded)) << length;
  }
}

}  // namespace
}  // namespace mbc::testing
