// The bytes of one MBC_STATE message through mbc-controller's decoding
// (bus::DecodeExact) and acceptance rules (CheckState). Contract: no crash,
// and an accepted state is one the tick can take: finite q and v, a base
// quaternion of norm near 1, a sequence number and a time stamp past the
// last accepted ones.
#include <cmath>
#include <cstdint>
#include <initializer_list>

#include "fuzz_check.h"
#include "mbc/bus/inbox.h"
#include "mbc/controller_service/state_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  mbc::lcmt_robot_state s{};
  if (!mbc::bus::DecodeExact(data, size, &s)) return 0;
  // Once as the first state of a run, once after an accepted state of run 7
  // with seq 10 at t = 10 ms.
  struct Previous {
    std::int64_t run_id, seq, utime;
  };
  for (const Previous& prev : {Previous{0, -1, INT64_MIN}, Previous{7, 10, 10000}}) {
    mbc::BalanceInput input;
    const char* why = mbc::CheckState(s, prev.run_id, prev.seq, prev.utime, &input);
    if (why != nullptr) continue;
    MBC_FUZZ_CHECK(prev.run_id == 0 || s.run_id == prev.run_id);
    MBC_FUZZ_CHECK(s.seq > prev.seq && s.utime > prev.utime);
    MBC_FUZZ_CHECK(input.q.allFinite() && input.v.allFinite());
    const double qn = input.q.segment<4>(3).norm();
    MBC_FUZZ_CHECK(qn >= 0.9 && qn <= 1.1);
    MBC_FUZZ_CHECK(mbc::IsValidBalanceInput(input));
  }
  return 0;
}
