// The bytes of one message through mbc-sim's receive thread, both as an
// MBC_COMMAND (CommandChecker) and as an MBC_PUSH (DecodePush), and as the
// text status that mbc run and the tools decode (bus::DecodeExact on
// lcmt_text_status, the other type with strings). A fuzzer rarely forges a
// CRC, so each input is checked once as it is and once resealed (its last
// four bytes replaced by the CRC-32 of the others). Contract: no crash and no
// exception; an accepted command is of our run, in a known mode, with finite
// torques within the limits, answering a published state with its time
// stamp, and the same bytes again are refused as a repeat; a decoded push has
// a NUL-terminated body name.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <initializer_list>

#include "fuzz_check.h"
#include "mbc/bus/inbox.h"
#include "mbc/bus/seal.h"
#include "mbc/lcmt_text_status.hpp"
#include "mbc/simulator/command_check.h"

namespace {

constexpr std::int64_t kRun = 7;
constexpr double kEffortLimit = 150.0;
constexpr std::int64_t kPublished = 20;  // states 0..20 published, utime 1000 * seq

void CheckCommandBytes(const std::uint8_t* data, std::size_t size) {
  using mbc::sim::CommandRejection;
  for (const std::int64_t run_id : {std::int64_t{0}, kRun}) {
    mbc::sim::CommandChecker checker;
    checker.set_run_id(run_id);
    std::array<double, mbc::sim::kCommandJoints> limits;
    limits.fill(kEffortLimit);
    checker.set_effort_limits(limits);
    for (std::int64_t seq = 0; seq <= kPublished; ++seq) checker.NotePublished(seq, 1000 * seq);
    mbc::lcmt_joint_command c{};
    CommandRejection why{};
    if (!checker.Check(data, size, &c, &why)) {
      MBC_FUZZ_CHECK(std::strcmp(mbc::sim::name(why), "unknown") != 0);
      continue;
    }
    MBC_FUZZ_CHECK(mbc::bus::SealIntact(data, size));
    MBC_FUZZ_CHECK(run_id == 0 || c.run_id == run_id);
    MBC_FUZZ_CHECK(c.mode == mbc::lcmt_joint_command::MODE_BALANCE ||
                   c.mode == mbc::lcmt_joint_command::MODE_DAMPING ||
                   c.mode == mbc::lcmt_joint_command::MODE_ZERO ||
                   c.mode == mbc::lcmt_joint_command::MODE_HOLD);
    for (double t : c.tau) MBC_FUZZ_CHECK(std::isfinite(t) && std::abs(t) <= kEffortLimit);
    MBC_FUZZ_CHECK(c.seq >= 0 && c.seq <= kPublished && c.utime == 1000 * c.seq);
    // The same bytes again are a copy of the command taken.
    MBC_FUZZ_CHECK(!checker.Check(data, size, &c, &why) && why == CommandRejection::kCopy);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  CheckCommandBytes(data, size);
  constexpr std::size_t kMaxResealed = 4096;
  if (size >= 4 && size <= kMaxResealed) {
    std::uint8_t sealed[kMaxResealed];
    std::memcpy(sealed, data, size);
    const std::uint32_t crc = mbc::bus::Crc32(sealed, size - 4);
    for (int i = 0; i < 4; ++i)
      sealed[size - 4 + i] = static_cast<std::uint8_t>(crc >> (24 - 8 * i));
    CheckCommandBytes(sealed, size);
  }
  mbc::sim::PushMail p;
  if (mbc::sim::DecodePush(data, size, &p)) {
    MBC_FUZZ_CHECK(std::memchr(p.body, '\0', sizeof(p.body)) != nullptr);
  }
  mbc::lcmt_text_status text;
  if (mbc::bus::DecodeExact(data, size, &text)) {
    MBC_FUZZ_CHECK(text.getEncodedSize() == static_cast<int>(size));
  }
  return 0;
}
