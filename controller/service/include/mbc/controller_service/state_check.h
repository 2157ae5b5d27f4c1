#pragma once

#include <array>
#include <cstdint>

#include "mbc/controller/balance_controller.h"
#include "mbc/controller/robot_model.h"
#include "mbc/lcmt_robot_state.hpp"

namespace mbc {

/// Why an MBC_STATE message was not used; the index of
/// lcmt_controller_status.states_rejected_by.
enum class StateRejection : int {
  kUndecodable = 0,  ///< wrong type (fingerprint), truncated or padded
  kCorrupted = 1,    ///< its crc32 does not match its bytes
  kOtherRun = 2,     ///< another run's run id
  kOutOfOrder = 3,   ///< seq not above the last accepted one
  kBadTime = 4,      ///< time stamp negative, not increasing, or inconsistent with seq
  kInvalid = 5,      ///< a value not finite or out of its physical range
};
inline constexpr int kNumStateRejections = 6;
inline constexpr int index(StateRejection r) { return static_cast<int>(r); }
/// Short name for summaries: "undecodable", "corrupted", "other_run", ...
const char* name(StateRejection r);
/// One line for people: "crc32 does not match (corrupted on the way)", ...
/// (the events' text when the check gave no reason of its own).
const char* describe(StateRejection r);

/// Ranges a measured state must lie in: what the robot can physically do,
/// far wider than what balancing does. The simulator does not enforce joint
/// limits, so a falling robot may pass them a little.
struct StateLimits {
  JointVector q_min = JointVector::Zero();  ///< URDF lower limits - kJointMargin_rad [rad]
  JointVector q_max = JointVector::Zero();  ///< URDF upper limits + kJointMargin_rad [rad]
  double max_joint_rate = 100;              ///< |theta_dot| [rad/s]
  double max_base_position = 1000;          ///< |p| per axis [m]
  double max_base_speed = 100;              ///< |v| per axis [m/s]
  double max_base_rate = 100;               ///< |omega| per axis [rad/s]

  static constexpr double kJointMargin_rad = 1.0;
  static StateLimits FromModel(const RobotModel& model);
};

/// mbc-controller's acceptance rules for a decoded, intact state (also used
/// by `mbc replay --through-controller`): the run id (the first one seen when
/// none is given), seq strictly increasing, utime >= 0 and increasing, by at
/// most 60 s and between 10 us and 1 s per seq step (a seq or utime that jumps
/// would otherwise lock out every later state), every value finite and within
/// StateLimits, a unit quaternion (norm in [0.9, 1.1]), contact flags 0 or 1.
/// Allocates nothing.
class StateAcceptor {
 public:
  StateAcceptor(const RobotModel& model, std::int64_t run_id);

  /// Checks s; when accepted, writes input->q, v and contact, remembers s's
  /// run id, seq and utime, and returns true. Otherwise sets *why and
  /// *reason (a fixed string) and returns false.
  bool Accept(const lcmt_robot_state& s, BalanceInput* input, StateRejection* why,
              const char** reason);

  std::int64_t run_id() const { return run_id_; }
  std::int64_t last_seq() const { return last_seq_; }
  std::int64_t last_utime() const { return last_utime_; }
  bool have_state() const { return last_seq_ >= 0; }

  static constexpr std::int64_t kMaxTimeGap_us = 60'000'000;
  static constexpr std::int64_t kMinStep_us = 10;
  static constexpr std::int64_t kMaxStep_us = 1'000'000;

 private:
  StateLimits limits_;
  std::int64_t run_id_ = 0;
  std::int64_t last_seq_ = -1;
  std::int64_t last_utime_ = -1;
};

}  // namespace mbc
