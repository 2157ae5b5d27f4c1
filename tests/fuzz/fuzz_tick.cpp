// One to four controller ticks (ComputeBalanceTorques) on arbitrary states,
// from a fresh workspace. Input: one byte of options (bit 0: the active-set
// CoP solver instead of Ceres; bits 1-2: strategy 0, 0.5, 1), then per tick
// q (19 doubles), v (18), friction (2) and two contact bytes, in the host's
// byte order. Contract: every torque finite and within the URDF limit,
// whatever the state.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>

#include "fuzz_check.h"
#include "mbc/controller/balance_controller.h"

namespace {

constexpr std::size_t kRecord =
    sizeof(double) * (mbc::kNq + mbc::kNv + mbc::kNumFeet) + mbc::kNumFeet;
constexpr int kMaxTicks = 4;

const mbc::RobotModel& Model() {
  static const mbc::RobotModel model = mbc::RobotModel::Default();
  return model;
}

const mbc::BalanceParams& DefaultParams() {
  static const mbc::BalanceParams params = mbc::LoadBalanceParams(mbc::DefaultBalanceParamsPath());
  return params;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1 + kRecord) return 0;
  mbc::BalanceParams params = DefaultParams();
  params.cop_solver = (data[0] & 1) ? mbc::CopSolver::kActiveSet : mbc::CopSolver::kCeres;
  params.strategy = 0.5 * std::min(2, (data[0] >> 1) & 3);
  const mbc::RobotModel& model = Model();
  auto ws = std::make_unique<mbc::BalanceWorkspace>(model, params);
  const std::uint8_t* p = data + 1;
  std::size_t left = size - 1;
  for (int tick = 0; tick < kMaxTicks && left >= kRecord; ++tick, p += kRecord, left -= kRecord) {
    mbc::BalanceInput in;
    std::memcpy(in.q.data(), p, sizeof(double) * mbc::kNq);
    std::memcpy(in.v.data(), p + sizeof(double) * mbc::kNq, sizeof(double) * mbc::kNv);
    std::memcpy(in.friction.data(), p + sizeof(double) * (mbc::kNq + mbc::kNv),
                sizeof(double) * mbc::kNumFeet);
    const std::uint8_t* contact = p + kRecord - mbc::kNumFeet;
    in.contact = {(contact[0] & 1) != 0, (contact[1] & 1) != 0};
    mbc::JointVector tau = mbc::JointVector::Constant(std::nan(""));
    mbc::ComputeBalanceTorques(model, params, in, ws.get(), &tau);
    for (int i = 0; i < mbc::kNumJoints; ++i) {
      MBC_FUZZ_CHECK(std::isfinite(tau(i)));
      MBC_FUZZ_CHECK(std::abs(tau(i)) <= model.joint(i).effort_limit);
    }
    if (!mbc::IsValidBalanceInput(in)) {
      MBC_FUZZ_CHECK(ws->status == mbc::TickStatus::kInvalidInput);
    }
  }
  return 0;
}
