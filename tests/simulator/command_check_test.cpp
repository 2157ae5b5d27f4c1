// What mbc-sim's receive thread makes of the bytes of one MBC_COMMAND or
// MBC_PUSH message (CommandChecker, DecodePush), without a bus.
#include "mbc/simulator/command_check.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "mbc/bus/seal.h"
#include "mbc/lcmt_push_request.hpp"
#include "mbc/lcmt_robot_state.hpp"

namespace mbc::sim {
namespace {

template <class Msg>
std::vector<std::uint8_t> Encode(const Msg& m) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(bytes.data(), 0, static_cast<int>(bytes.size())),
            static_cast<int>(bytes.size()));
  return bytes;
}

template <class Msg>
std::vector<std::uint8_t> Sealed(Msg m) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  EXPECT_EQ(bus::EncodeSealed(&m, bytes.data(), static_cast<int>(bytes.size())),
            static_cast<int>(bytes.size()));
  return bytes;
}

// The answer to state seq (published at utime 1000 * seq) of run run_id.
lcmt_joint_command Command(std::int64_t run_id, std::int64_t seq = 5) {
  lcmt_joint_command c{};
  c.run_id = run_id;
  c.seq = seq;
  c.utime = 1000 * seq;
  c.mode = lcmt_joint_command::MODE_BALANCE;
  for (int i = 0; i < kCommandJoints; ++i) c.tau[i] = 0.5 * i;
  return c;
}

// Run 7, limits of 100 N m, states 0..9 published.
CommandChecker Checker(std::int64_t run_id = 7) {
  CommandChecker checker;
  checker.set_run_id(run_id);
  std::array<double, kCommandJoints> limits;
  limits.fill(100.0);
  checker.set_effort_limits(limits);
  for (std::int64_t seq = 0; seq < 10; ++seq) checker.NotePublished(seq, 1000 * seq);
  return checker;
}

CommandRejection Verdict(const std::vector<std::uint8_t>& bytes, std::int64_t run_id = 7) {
  CommandChecker checker = Checker(run_id);
  lcmt_joint_command out{};
  CommandRejection why{};
  if (checker.Check(bytes.data(), bytes.size(), &out, &why))
    return static_cast<CommandRejection>(-1);
  return why;
}
constexpr auto kAccepted = static_cast<CommandRejection>(-1);

TEST(CommandChecker, AcceptsASealedAnswerOfTheRun) {
  CommandChecker checker = Checker();
  const auto bytes = Sealed(Command(7));
  lcmt_joint_command out{};
  CommandRejection why{};
  ASSERT_TRUE(checker.Check(bytes.data(), bytes.size(), &out, &why)) << name(why);
  EXPECT_EQ(out.seq, 5);
  EXPECT_EQ(out.tau[11], 5.5);
  EXPECT_EQ(Verdict(bytes, 0), kAccepted);  // run id 0: any run
}

TEST(CommandChecker, RefusesEachFaultWithItsReason) {
  auto bytes = Sealed(Command(7));
  EXPECT_EQ(Verdict(Sealed(Command(8))), CommandRejection::kOtherRun);
  EXPECT_EQ(Verdict(std::vector<std::uint8_t>(bytes.begin(), bytes.end() - 1)),
            CommandRejection::kUndecodable);
  EXPECT_EQ(Verdict(Sealed(lcmt_robot_state{})), CommandRejection::kUndecodable);
  EXPECT_EQ(Verdict(Encode(Command(7))), CommandRejection::kCorrupted);  // crc32 0
  bytes[20] ^= 0x10;
  EXPECT_EQ(Verdict(bytes), CommandRejection::kCorrupted);
  lcmt_joint_command c = Command(7);
  c.mode = 9;
  EXPECT_EQ(Verdict(Sealed(c)), CommandRejection::kInvalidMode);
  for (std::int8_t mode : {lcmt_joint_command::MODE_BALANCE, lcmt_joint_command::MODE_DAMPING,
                           lcmt_joint_command::MODE_ZERO, lcmt_joint_command::MODE_HOLD}) {
    c.mode = mode;
    EXPECT_EQ(Verdict(Sealed(c)), kAccepted) << static_cast<int>(mode);
  }
  c = Command(7);
  c.tau[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(Verdict(Sealed(c)), CommandRejection::kNonFinite);
  c.tau[3] = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(Verdict(Sealed(c)), CommandRejection::kNonFinite);
  c.tau[3] = 100.5;
  EXPECT_EQ(Verdict(Sealed(c)), CommandRejection::kOverLimit);
  c.tau[3] = -100.0;  // at the limit: taken
  EXPECT_EQ(Verdict(Sealed(c)), kAccepted);
  EXPECT_EQ(Verdict(Sealed(Command(7, 10))), CommandRejection::kFutureSeq);
  EXPECT_EQ(Verdict(Sealed(Command(7, -1))), CommandRejection::kFutureSeq);
  c = Command(7);
  c.utime += 1;
  EXPECT_EQ(Verdict(Sealed(c)), CommandRejection::kBadTime);
}

TEST(CommandChecker, TheFirstAnswerToAStateIsTheOne) {
  CommandChecker checker = Checker();
  lcmt_joint_command out{};
  CommandRejection why{};
  const auto five = Sealed(Command(7, 5));
  ASSERT_TRUE(checker.Check(five.data(), five.size(), &out, &why));
  // The same command again is a copy; another answer to state 5 is repeated,
  // and so is one with only another time stamp or mode.
  EXPECT_FALSE(checker.Check(five.data(), five.size(), &out, &why));
  EXPECT_EQ(why, CommandRejection::kCopy);
  lcmt_joint_command other = Command(7, 5);
  other.tau[0] += 1e-9;
  const auto another = Sealed(other);
  EXPECT_FALSE(checker.Check(another.data(), another.size(), &out, &why));
  EXPECT_EQ(why, CommandRejection::kRepeated);
  other = Command(7, 5);
  other.mode = lcmt_joint_command::MODE_DAMPING;
  const auto damping = Sealed(other);
  EXPECT_FALSE(checker.Check(damping.data(), damping.size(), &out, &why));
  EXPECT_EQ(why, CommandRejection::kRepeated);
  // And the copy is still known as one after those.
  EXPECT_FALSE(checker.Check(five.data(), five.size(), &out, &why));
  EXPECT_EQ(why, CommandRejection::kCopy);
  const auto four = Sealed(Command(7, 4));
  EXPECT_FALSE(checker.Check(four.data(), four.size(), &out, &why));
  EXPECT_EQ(why, CommandRejection::kOutOfOrder);
  EXPECT_EQ(out.seq, 4);  // what decoded, for the status line
  const auto six = Sealed(Command(7, 6));
  EXPECT_TRUE(checker.Check(six.data(), six.size(), &out, &why));
}

// A state older than the ring of published states cannot be answered: its
// slot holds a newer state, so the time stamp cannot match.
TEST(CommandChecker, AnswersToStatesOutOfTheRingAreRefused) {
  CommandChecker checker = Checker();
  for (std::int64_t seq = 10; seq < 10 + CommandChecker::kPublishedRing; ++seq) {
    checker.NotePublished(seq, 1000 * seq);
  }
  lcmt_joint_command out{};
  CommandRejection why{};
  const auto old = Sealed(Command(7, 5));
  EXPECT_FALSE(checker.Check(old.data(), old.size(), &out, &why));
  EXPECT_EQ(why, CommandRejection::kBadTime);
}

TEST(CommandChecker, NamesAndDescriptions) {
  EXPECT_STREQ(name(CommandRejection::kUndecodable), "undecodable");
  EXPECT_STREQ(name(CommandRejection::kRepeated), "repeated");
  EXPECT_STREQ(name(CommandRejection::kCopy), "copy");
  EXPECT_STREQ(describe(CommandRejection::kCorrupted),
               "crc32 does not match (corrupted on the way)");
  EXPECT_STREQ(name(static_cast<CommandRejection>(kNumCommandRejections)), "unknown");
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
  auto padded = bytes;
  padded.push_back(0);
  EXPECT_FALSE(DecodePush(padded.data(), padded.size(), &mail));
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
