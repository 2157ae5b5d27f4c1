// The bytes of one message through mbc-sim's receive thread, both as an
// MBC_COMMAND (CheckCommand) and as an MBC_PUSH (DecodePush), and as the
// text status that mbc run and the tools decode (bus::DecodeExact on
// lcmt_text_status, the other type with strings). Contract: no crash and no
// exception; an accepted command is of our run and every torque is finite;
// a decoded push has a NUL-terminated body name.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <initializer_list>

#include "fuzz_check.h"
#include "mbc/bus/inbox.h"
#include "mbc/lcmt_text_status.hpp"
#include "mbc/simulator/command_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  constexpr std::int64_t kRun = 7;
  for (const std::int64_t run_id : {std::int64_t{0}, kRun}) {
    mbc::lcmt_joint_command c{};
    const mbc::sim::CommandVerdict v = mbc::sim::CheckCommand(data, size, run_id, &c);
    if (v != mbc::sim::CommandVerdict::kAccepted) continue;
    MBC_FUZZ_CHECK(run_id == 0 || c.run_id == run_id);
    for (double t : c.tau) MBC_FUZZ_CHECK(std::isfinite(t));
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
