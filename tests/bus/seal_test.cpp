// The crc32 that closes lcmt_robot_state and lcmt_joint_command.
#include "mbc/bus/seal.h"

#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mbc/bus/inbox.h"
#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_robot_state.hpp"

namespace mbc::bus {
namespace {

TEST(Seal, Crc32OfTheCheckString) {
  // The standard check value of CRC-32/ISO-HDLC (zlib's crc32).
  EXPECT_EQ(Crc32("123456789", 9), 0xCBF43926u);
  EXPECT_EQ(Crc32("", 0), 0u);
  EXPECT_EQ(Crc32("The quick brown fox jumps over the lazy dog", 43), 0x414FA339u);
  const unsigned char zeros[32] = {};
  EXPECT_EQ(Crc32(zeros, sizeof(zeros)), 0x190A55ADu);
}

std::vector<std::uint8_t> ReadCorpus(const std::string& name) {
  std::ifstream in(std::string(MBC_SOURCE_DIR) + "/tests/fuzz/corpus/" + name, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Seal, SealsWrittenByPythonsZlibCheck) {
  // tests/fuzz/make_seeds.py sealed these with Python's zlib.crc32.
  for (const char* name : {"state/standing", "state/moving", "command/valid", "command/damping"}) {
    const std::vector<std::uint8_t> bytes = ReadCorpus(name);
    ASSERT_GT(bytes.size(), 4u) << name;
    EXPECT_TRUE(SealIntact(bytes.data(), bytes.size())) << name;
  }
  const std::vector<std::uint8_t> corrupted = ReadCorpus("state/corrupted");
  ASSERT_GT(corrupted.size(), 4u);
  EXPECT_FALSE(SealIntact(corrupted.data(), corrupted.size()));
}

TEST(Seal, SealedMessagesDecodeAndCheck) {
  lcmt_joint_command c{};
  c.utime = 12345;
  c.run_id = 7;
  c.seq = 11;
  for (int i = 0; i < 12; ++i) c.tau[i] = 1.5 * i;
  std::uint8_t buf[512];
  const int n = EncodeSealed(&c, buf, sizeof(buf));
  ASSERT_EQ(n, c.getEncodedSize());
  EXPECT_TRUE(SealIntact(buf, static_cast<std::size_t>(n)));
  lcmt_joint_command d;
  ASSERT_TRUE(DecodeExact(buf, static_cast<std::size_t>(n), &d));
  EXPECT_EQ(d.crc32, c.crc32);
  EXPECT_EQ(d.seq, 11);
  // The plain encoding of the same message carries the same CRC.
  std::uint8_t plain[512];
  ASSERT_EQ(c.encode(plain, 0, sizeof(plain)), n);
  EXPECT_EQ(std::memcmp(plain, buf, static_cast<std::size_t>(n)), 0);
  EXPECT_EQ(EncodeSealed(&c, buf, 10), -1);
}

TEST(Seal, EveryOneByteChangeIsDetected) {
  lcmt_robot_state s{};
  s.utime = 1000;
  s.q[3] = 1;
  for (int i = 0; i < 12; ++i) s.q[7 + i] = 0.1 * i;
  std::uint8_t buf[512];
  const int n = EncodeSealed(&s, buf, sizeof(buf));
  ASSERT_GT(n, 0);
  for (int at = 0; at < n; ++at) {
    for (int mask = 1; mask < 256; mask += 7) {
      buf[at] ^= static_cast<std::uint8_t>(mask);
      EXPECT_FALSE(SealIntact(buf, static_cast<std::size_t>(n))) << at << " " << mask;
      buf[at] ^= static_cast<std::uint8_t>(mask);
    }
  }
  EXPECT_TRUE(SealIntact(buf, static_cast<std::size_t>(n)));
  // Unsealed (crc32 = 0) and too short.
  s.crc32 = 0;
  ASSERT_EQ(s.encode(buf, 0, sizeof(buf)), n);
  EXPECT_FALSE(SealIntact(buf, static_cast<std::size_t>(n)));
  EXPECT_FALSE(SealIntact(buf, 3));
}

}  // namespace
}  // namespace mbc::bus
