// The bytes of one MBC_STATE message through mbc-controller's decoding
// (bus::DecodeExact), its seal check (bus::SealIntact) and its acceptance
// rules (StateAcceptor). A fuzzer rarely forges a CRC, so the acceptor sees
// every input that decodes, sealed or not. Contract: no crash; an accepted
// state is one the tick can take (of the run, newer in seq and time, finite,
// in range, a unit quaternion, contact flags 0 or 1); a refused one leaves the
// tick's input as it was.
#include <cmath>
#include <cstdint>
#include <cstring>

#include "fuzz_check.h"
#include "mbc/bus/inbox.h"
#include "mbc/bus/seal.h"
#include "mbc/controller_service/state_check.h"

namespace {

const mbc::RobotModel& Model() {
  static const mbc::RobotModel model = mbc::RobotModel::Default();
  return model;
}

// A standing state of run 7, seq 10 at t = 10 ms: accepted first, so that the
// fuzzed state is checked against a history.
mbc::lcmt_robot_state Standing() {
  mbc::lcmt_robot_state s{};
  s.run_id = 7;
  s.seq = 10;
  s.utime = 10000;
  s.q[2] = 0.85;
  s.q[3] = 1.0;
  s.foot_contact[0] = s.foot_contact[1] = 1;
  return s;
}

void CheckAgainst(const mbc::lcmt_robot_state& s, mbc::StateAcceptor* acceptor) {
  static const mbc::StateLimits limits = mbc::StateLimits::FromModel(Model());
  const std::int64_t run_id = acceptor->run_id();
  const std::int64_t last_seq = acceptor->last_seq();
  const std::int64_t last_utime = acceptor->last_utime();
  mbc::BalanceInput input;
  input.q.setConstant(-3.0);
  const mbc::BalanceInput before = input;
  mbc::StateRejection why{};
  const char* reason = nullptr;
  if (!acceptor->Accept(s, &input, &why, &reason)) {
    MBC_FUZZ_CHECK(reason != nullptr);
    MBC_FUZZ_CHECK(input.q == before.q && input.v == before.v);
    MBC_FUZZ_CHECK(acceptor->last_seq() == last_seq && acceptor->last_utime() == last_utime);
    return;
  }
  MBC_FUZZ_CHECK(run_id == 0 || s.run_id == run_id);
  MBC_FUZZ_CHECK(s.seq > last_seq && s.utime > last_utime && s.utime >= 0);
  MBC_FUZZ_CHECK(input.q.allFinite() && input.v.allFinite());
  const double qn = input.q.segment<4>(3).norm();
  MBC_FUZZ_CHECK(qn >= 0.9 && qn <= 1.1);
  for (int i = 0; i < mbc::kNumJoints; ++i) {
    MBC_FUZZ_CHECK(input.q(7 + i) >= limits.q_min(i) && input.q(7 + i) <= limits.q_max(i));
  }
  for (int f = 0; f < mbc::kNumFeet; ++f) {
    MBC_FUZZ_CHECK(s.foot_contact[f] == 0 || s.foot_contact[f] == 1);
  }
  MBC_FUZZ_CHECK(mbc::IsValidBalanceInput(input));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  mbc::lcmt_robot_state s{};
  if (!mbc::bus::DecodeExact(data, size, &s)) return 0;
  // The seal covers every byte before it: a state that decodes and is
  // sealed re-encodes to the same bytes.
  if (mbc::bus::SealIntact(data, size)) {
    std::uint8_t again[512];
    mbc::lcmt_robot_state copy = s;
    MBC_FUZZ_CHECK(mbc::bus::EncodeSealed(&copy, again, sizeof(again)) == static_cast<int>(size));
    MBC_FUZZ_CHECK(std::memcmp(again, data, size) == 0);
  }
  // As the first state of a run (any run id taken), and after an accepted
  // state of run 7.
  mbc::StateAcceptor first(Model(), 0);
  CheckAgainst(s, &first);
  mbc::StateAcceptor after(Model(), 0);
  mbc::BalanceInput input;
  mbc::StateRejection why{};
  const char* reason = nullptr;
  MBC_FUZZ_CHECK(after.Accept(Standing(), &input, &why, &reason));
  CheckAgainst(s, &after);
  return 0;
}
