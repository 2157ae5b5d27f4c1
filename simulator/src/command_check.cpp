#include "mbc/simulator/command_check.h"

#include <climits>
#include <cmath>

#include "mbc/lcmt_push_request.hpp"

namespace mbc {
namespace sim {

static_assert(sizeof(lcmt_joint_command::tau) / sizeof(double) == kCommandJoints,
              "one torque per joint");

CommandVerdict CheckCommand(const void* data, std::size_t size, std::int64_t run_id,
                            lcmt_joint_command* out) {
  if (size > static_cast<std::size_t>(INT_MAX)) return CommandVerdict::kUndecodable;
  if (out->decode(data, 0, static_cast<int>(size)) < 0) return CommandVerdict::kUndecodable;
  if (run_id != 0 && out->run_id != run_id) return CommandVerdict::kOtherRun;
  for (int i = 0; i < kCommandJoints; ++i) {
    if (!std::isfinite(out->tau[i])) return CommandVerdict::kNonFinite;
  }
  return CommandVerdict::kAccepted;
}

bool DecodePush(const void* data, std::size_t size, PushMail* out) {
  if (size > static_cast<std::size_t>(INT_MAX)) return false;
  lcmt_push_request msg{};
  if (msg.decode(data, 0, static_cast<int>(size)) < 0) return false;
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
