#pragma once

#include <cstdint>

#include "mbc/controller/balance_controller.h"
#include "mbc/lcmt_robot_state.hpp"

namespace mbc {

/// The rules by which mbc-controller accepts one decoded MBC_STATE: the run
/// (run_id 0 = any run), a sequence number and a time stamp past the last
/// accepted ones, then finite values and a unit base quaternion
/// (IsValidBalanceInput). Returns nullptr when the state is accepted, else
/// the reason. Writes input->q, v and contact once the ordering checks pass;
/// leaves input->friction as it is. Allocates nothing.
const char* CheckState(const lcmt_robot_state& s, std::int64_t run_id, std::int64_t last_seq,
                       std::int64_t last_utime, BalanceInput* input);

}  // namespace mbc
