#pragma once
// What mbc-sim's receive thread does with the bytes of one MBC_COMMAND or
// MBC_PUSH message, apart from the process (so that it can be tested and
// fuzzed without a bus).

#include <cstddef>
#include <cstdint>

#include "mbc/lcmt_joint_command.hpp"

namespace mbc {
namespace sim {

constexpr int kCommandJoints = 12;

/// The verdict on one MBC_COMMAND message.
enum class CommandVerdict {
  kAccepted,     ///< decoded, this run, every torque finite
  kUndecodable,  ///< another type or too short: never applied
  kOtherRun,     ///< a run id other than ours on a shared bus
  kNonFinite,    ///< a NaN or infinite torque: never applied
};

/// Decodes one MBC_COMMAND message (LCM decoding: the fingerprint and the
/// fields must be there; bytes after them are ignored) and checks it for
/// run run_id (0 = any run) and finite torques. Writes *out when it decodes.
CommandVerdict CheckCommand(const void* data, std::size_t size, std::int64_t run_id,
                            lcmt_joint_command* out);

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

/// Decodes one MBC_PUSH message into *out; false when it does not decode as
/// lcmt_push_request (then *out is untouched), also for a body length field
/// <= 0 (lcmtypes/guard_string_lengths.cmake). The values are checked later,
/// when the simulator schedules the push.
bool DecodePush(const void* data, std::size_t size, PushMail* out);

}  // namespace sim
}  // namespace mbc
