#include "mbc/controller_service/state_check.h"

namespace mbc {

const char* CheckState(const lcmt_robot_state& s, std::int64_t run_id, std::int64_t last_seq,
                       std::int64_t last_utime, BalanceInput* input) {
  if (run_id != 0 && s.run_id != run_id) return "state from another run";
  if (s.seq <= last_seq) return "state out of order or repeated";
  if (s.utime <= last_utime) return "state time stamp not increasing";
  for (int i = 0; i < kNq; ++i) input->q(i) = s.q[i];
  for (int i = 0; i < kNv; ++i) input->v(i) = s.v[i];
  input->contact = {s.foot_contact[0] != 0, s.foot_contact[1] != 0};
  if (!IsValidBalanceInput(*input)) return "state not finite or quaternion not unit";
  return nullptr;
}

}  // namespace mbc
