// The controller's sizes and codes against the message schema (lcmtypes/):
// the core knows no LCM, so they are tied here, where both are visible.
// Compile-time only.
#include <type_traits>

#include "mbc/controller/balance_controller.h"
#include "mbc/controller/robot_model.h"
#include "mbc/controller_service/state_check.h"
#include "mbc/lcmt_controller_status.hpp"
#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_robot_state.hpp"

namespace mbc {
namespace {

template <class Array>
constexpr int Length() {
  return static_cast<int>(std::extent_v<Array>);
}
template <class E>
constexpr int Code(E e) {
  return static_cast<int>(e);
}

using Status = lcmt_controller_status;

static_assert(kNumJoints == lcmt_robot_state::NUM_JOINTS);
static_assert(kNumJoints == lcmt_joint_command::NUM_JOINTS);
static_assert(kNq == lcmt_robot_state::NUM_Q && kNq == Length<decltype(lcmt_robot_state::q)>());
static_assert(kNv == lcmt_robot_state::NUM_V && kNv == Length<decltype(lcmt_robot_state::v)>());
static_assert(kNumFeet == lcmt_robot_state::NUM_FEET &&
              kNumFeet == Length<decltype(lcmt_robot_state::foot_contact)>());
static_assert(kNumJoints == Length<decltype(lcmt_joint_command::tau)>());
static_assert(kNumFeet == Length<decltype(Status::foot_force)>() &&
              kNumFeet == Length<decltype(Status::foot_cop)>() &&
              kNumFeet == Length<decltype(Status::foot_normal_moment)>());

static_assert(Code(Support::kDouble) == Status::SUPPORT_DOUBLE);
static_assert(Code(Support::kLeft) == Status::SUPPORT_LEFT);
static_assert(Code(Support::kRight) == Status::SUPPORT_RIGHT);
static_assert(Code(Support::kNone) == Status::SUPPORT_NONE);

static_assert(Code(TickStatus::kOk) == Status::STATUS_OK);
static_assert(Code(TickStatus::kSolverFallback) == Status::STATUS_SOLVER_FALLBACK);
static_assert(Code(TickStatus::kInvalidInput) == Status::STATUS_INVALID_INPUT);

static_assert(Code(kFaultNnlsIterations) == Status::FAULT_NNLS_ITERATIONS);
static_assert(Code(kFaultCopSolver) == Status::FAULT_COP_SOLVER);
static_assert(Code(kFaultTorqueClamped) == Status::FAULT_TORQUE_CLAMPED);
static_assert(Code(kFaultJointAccelerations) == Status::FAULT_JOINT_ACCELERATIONS);

static_assert(kNumStateRejections == Status::NUM_REJECT &&
              kNumStateRejections == Length<decltype(Status::states_rejected_by)>());
static_assert(index(StateRejection::kUndecodable) == Status::REJECT_UNDECODABLE);
static_assert(index(StateRejection::kCorrupted) == Status::REJECT_CORRUPTED);
static_assert(index(StateRejection::kOtherRun) == Status::REJECT_OTHER_RUN);
static_assert(index(StateRejection::kOutOfOrder) == Status::REJECT_OUT_OF_ORDER);
static_assert(index(StateRejection::kBadTime) == Status::REJECT_BAD_TIME);
static_assert(index(StateRejection::kInvalid) == Status::REJECT_INVALID);

}  // namespace
}  // namespace mbc
