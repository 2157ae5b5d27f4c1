#pragma once
// What mbc-sim's receive thread does with the bytes of one MBC_COMMAND or
// MBC_PUSH message, apart from the process, so that it can be tested and
// fuzzed without a bus (docs/reliability.md, What every receiver checks).

#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_robot_state.hpp"
#include "mbc/simulator/simulator.h"

namespace mbc {
namespace sim {

constexpr int kCommandJoints = lcmt_joint_command::NUM_JOINTS;

// The simulator's sizes against the message schema (the core knows no LCM).
static_assert(kCommandJoints == kNumJoints && kNumJoints == lcmt_robot_state::NUM_JOINTS);
static_assert(kCommandJoints == static_cast<int>(std::extent_v<decltype(lcmt_joint_command::tau)>));
static_assert(kNq == lcmt_robot_state::NUM_Q &&
              kNq == static_cast<int>(std::extent_v<decltype(lcmt_robot_state::q)>));
static_assert(kNv == lcmt_robot_state::NUM_V &&
              kNv == static_cast<int>(std::extent_v<decltype(lcmt_robot_state::v)>));

/// Why a command was not taken; the keys of the summary's commands_rejected_by.
enum class CommandRejection : int {
  kUndecodable = 0,  ///< wrong type, truncated or padded
  kCorrupted,        ///< crc32 does not match its bytes
  kOtherRun,         ///< another run's run id
  kInvalidMode,      ///< mode not one of MODE_*
  kNonFinite,        ///< a torque is NaN or infinite
  kOverLimit,        ///< a torque beyond the URDF effort limit
  kFutureSeq,        ///< answers a state not yet published
  kBadTime,          ///< utime is not that of the state it answers (or that state is too old)
  kOutOfOrder,       ///< older than the newest command taken
  kRepeated,         ///< a second, different answer to the state of the newest command taken
  /// The newest command taken again, the same in every field: a duplicate,
  /// or the controller's answer to a state the simulator published again
  /// (lockstep, docs/running.md). Harmless: counted, not a rejection.
  kCopy,
};
constexpr int kNumCommandRejections = 11;
/// Short name: "undecodable", "corrupted", "other_run", ...
const char* name(CommandRejection r);
/// One line for people: "crc32 does not match (corrupted on the way)", ...
const char* describe(CommandRejection r);

/// mbc-sim's acceptance rules for MBC_COMMAND: decodes exactly, the seal
/// intact, the run's run id (0 = any run), a known mode, finite torques
/// within the effort limits, and an answer to a state already published (its
/// seq and utime), not older than and not a second answer to the newest
/// command taken. The first answer to a state is the one: a later one is a
/// duplicate, or the controller's damping answer to a duplicated state, and
/// taking it could displace the real answer before the simulation used it.
/// Allocates nothing; not thread-safe (mbc-sim calls it under its mailbox lock).
class CommandChecker {
 public:
  /// A torque limit of +inf per joint until set_effort_limits.
  CommandChecker();

  void set_run_id(std::int64_t run_id) { run_id_ = run_id; }
  void set_effort_limits(const std::array<double, kCommandJoints>& limits) { effort_ = limits; }
  /// Called before state seq is published, so that its answer can be checked.
  void NotePublished(std::int64_t seq, std::int64_t utime);

  /// Decodes data into *msg and checks it. Returns true when it may be taken
  /// (then the checker remembers it as the newest command taken); otherwise
  /// sets *why. *msg holds what decoded (seq -1 when nothing did).
  bool Check(const void* data, std::size_t size, lcmt_joint_command* msg, CommandRejection* why);

  /// States remembered for the check of a command's time stamp: about 1 s at 1 kHz.
  static constexpr int kPublishedRing = 1024;

 private:
  struct Published {
    std::int64_t seq = -1;
    std::int64_t utime = 0;
  };
  std::int64_t run_id_ = 0;
  std::array<double, kCommandJoints> effort_{};
  std::int64_t published_seq_ = -1;
  std::array<Published, kPublishedRing> published_{};
  /// The newest command taken (its seq -1 before the first).
  lcmt_joint_command taken_{};
};

/// A push request, copied out of the receive thread without allocating.
struct PushMail {
  std::int64_t run_id = 0;
  std::int64_t push_id = 0;
  char body[64] = {};          ///< NUL-terminated, cut to 63 characters
  bool body_too_long = false;  ///< the name did not fit: the push is refused
  double point[3] = {};
  double force[3] = {};
  double start_time = -1.0;
  double duration = 0.0;
};

/// Decodes one MBC_PUSH message exactly into *out; false when it does not
/// decode as lcmt_push_request (then *out is untouched), also for a body
/// length field <= 0 (lcmtypes/guard_string_lengths.cmake). The values are
/// checked later, when the simulator schedules the push.
bool DecodePush(const void* data, std::size_t size, PushMail* out);

}  // namespace sim
}  // namespace mbc
