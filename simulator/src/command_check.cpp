#include "mbc/simulator/command_check.h"

#include <cmath>
#include <cstring>
#include <limits>

#include "mbc/bus/inbox.h"
#include "mbc/bus/seal.h"
#include "mbc/lcmt_push_request.hpp"

namespace mbc {
namespace sim {

const char* name(CommandRejection r) {
  static const char* const kNames[kNumCommandRejections] = {
      "undecodable", "corrupted", "other_run",    "invalid_mode", "non_finite", "over_limit",
      "future_seq",  "bad_time",  "out_of_order", "repeated",     "copy"};
  const int i = static_cast<int>(r);
  return i >= 0 && i < kNumCommandRejections ? kNames[i] : "unknown";
}

const char* describe(CommandRejection r) {
  static const char* const kText[kNumCommandRejections] = {
      "could not decode (wrong type or size)",
      "crc32 does not match (corrupted on the way)",
      "from another run",
      "mode is not one of MODE_BALANCE, MODE_DAMPING, MODE_ZERO, MODE_HOLD",
      "non-finite torque",
      "torque beyond the URDF effort limit",
      "answers a state not yet published",
      "time stamp is not that of the state it answers",
      "older than the newest command taken (out of order)",
      "a second answer to a state already answered",
      "the command already taken, again (a duplicate, or the answer to a state sent again)"};
  const int i = static_cast<int>(r);
  return i >= 0 && i < kNumCommandRejections ? kText[i] : "unknown";
}

CommandChecker::CommandChecker() {
  effort_.fill(std::numeric_limits<double>::infinity());
  taken_.seq = -1;
}

void CommandChecker::NotePublished(std::int64_t seq, std::int64_t utime) {
  published_seq_ = seq;
  published_[static_cast<std::size_t>(seq % kPublishedRing)] = {seq, utime};
}

bool CommandChecker::Check(const void* data, std::size_t size, lcmt_joint_command* msg,
                           CommandRejection* why) {
  auto reject = [why](CommandRejection r) {
    *why = r;
    return false;
  };
  *msg = lcmt_joint_command{};
  msg->seq = -1;
  if (!bus::DecodeExact(data, size, msg)) return reject(CommandRejection::kUndecodable);
  if (!bus::SealIntact(data, size)) return reject(CommandRejection::kCorrupted);
  // A command of another run on a shared bus must not displace ours.
  if (run_id_ != 0 && msg->run_id != run_id_) return reject(CommandRejection::kOtherRun);
  if (msg->mode != lcmt_joint_command::MODE_BALANCE &&
      msg->mode != lcmt_joint_command::MODE_DAMPING && msg->mode != lcmt_joint_command::MODE_ZERO &&
      msg->mode != lcmt_joint_command::MODE_HOLD) {
    return reject(CommandRejection::kInvalidMode);
  }
  for (int i = 0; i < kCommandJoints; ++i) {
    if (!std::isfinite(msg->tau[i])) return reject(CommandRejection::kNonFinite);
  }
  for (int i = 0; i < kCommandJoints; ++i) {
    if (std::abs(msg->tau[i]) > effort_[static_cast<std::size_t>(i)]) {
      return reject(CommandRejection::kOverLimit);
    }
  }
  if (msg->seq > published_seq_ || msg->seq < 0) return reject(CommandRejection::kFutureSeq);
  const Published& p = published_[static_cast<std::size_t>(msg->seq % kPublishedRing)];
  if (p.seq != msg->seq || p.utime != msg->utime) return reject(CommandRejection::kBadTime);
  if (taken_.seq >= 0) {
    if (msg->seq < taken_.seq) return reject(CommandRejection::kOutOfOrder);
    if (msg->seq == taken_.seq) {
      const bool same = msg->utime == taken_.utime && msg->mode == taken_.mode &&
                        std::memcmp(msg->tau, taken_.tau, sizeof(msg->tau)) == 0;
      return reject(same ? CommandRejection::kCopy : CommandRejection::kRepeated);
    }
  }
  taken_ = *msg;
  return true;
}

bool DecodePush(const void* data, std::size_t size, PushMail* out) {
  lcmt_push_request msg{};
  if (!bus::DecodeExact(data, size, &msg)) return false;
  PushMail& p = *out;
  p = PushMail();
  p.run_id = msg.run_id;
  p.push_id = msg.push_id;
  p.body_too_long = msg.body.size() >= sizeof(p.body);
  msg.body.copy(p.body, sizeof(p.body) - 1);
  for (int i = 0; i < 3; ++i) {
    p.point[i] = msg.point[i];
    p.force[i] = msg.force[i];
  }
  p.start_time = msg.start_time;
  p.duration = msg.duration;
  return true;
}

}  // namespace sim
}  // namespace mbc
