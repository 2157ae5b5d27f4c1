#pragma once
// The mailbox between mbc-sim's LCM receive thread and its simulation thread:
// the newest command taken and the pushes queued since the last period.

#include <array>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>

#include "mbc/lcmt_joint_command.hpp"
#include "mbc/simulator/command_check.h"

namespace mbc {
namespace sim {

/// Pushes received from MBC_PUSH beyond this many in one control period are refused.
constexpr int kMaxQueuedPushes = 16;

/// A command the mailbox took, copied out of the LCM handler. Only commands
/// that passed every check of CommandChecker get here, so the torques are
/// finite and within the effort limits.
struct CommandMail {
  bool valid = false;  ///< false until a command has been taken ("no message yet")
  std::int64_t run_id = 0;
  std::int64_t seq = -1;
  std::int64_t utime = 0;
  std::int8_t mode = 0;
  std::array<double, kCommandJoints> tau{};  ///< model order [N m]
  std::int64_t received_ns = 0;              ///< when the handler took it (bus::MonotonicNs)
};

/// What the mailbox refused: commands by CommandRejection with the seq of the
/// last one of each kind (-1 when it did not decode), and pushes that did not
/// decode or found the queue full.
struct MailboxRejections {
  std::array<std::int64_t, kNumCommandRejections> commands{};
  std::array<std::int64_t, kNumCommandRejections> last_seq{};
  std::int64_t pushes_undecodable = 0;
  std::int64_t pushes_overflowed = 0;
};

/// Checks every incoming command against what it can know (the run id, the
/// torque limits, the states published so far; CommandChecker) and keeps the
/// newest one taken; a refused command is counted and never replaces the last
/// good one. Queues pushes for the simulation thread. Every method is
/// thread-safe (one mutex); nothing allocates after construction.
class CommandMailbox {
 public:
  /// Commands of other runs are counted and dropped on receipt.
  void set_run_id(std::int64_t run_id);
  void set_effort_limits(const std::array<double, kCommandJoints>& limits);
  /// Called before state seq is published, so that its answer can be checked.
  void NotePublished(std::int64_t seq, std::int64_t utime);

  /// The bytes of one MBC_COMMAND message (the LCM handler).
  void OnCommand(const void* data, std::size_t size);
  /// The bytes of one MBC_PUSH message (the LCM handler).
  void OnPush(const void* data, std::size_t size);

  /// The newest command taken and its version: the number of commands taken
  /// so far (0 = none yet).
  void Latest(CommandMail* out, std::int64_t* out_version) const;
  /// Waits until the version passes `version` or timeout_ns passes; true
  /// when it has passed.
  bool WaitNewer(std::int64_t version, std::int64_t timeout_ns);
  /// Moves up to `capacity` queued pushes into out[]; returns how many.
  int TakePushes(PushMail* out, int capacity);

  void Rejections(MailboxRejections* out) const;
  /// Every MBC_COMMAND message handed in, taken or not.
  std::int64_t commands_received() const;

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  CommandChecker checker_;
  lcmt_joint_command msg_;  ///< decoding scratch
  CommandMail command_;
  std::int64_t command_version_ = 0;
  std::int64_t commands_received_ = 0;
  MailboxRejections rejections_;
  std::array<PushMail, kMaxQueuedPushes> pushes_{};
  int num_pushes_ = 0;
};

}  // namespace sim
}  // namespace mbc
