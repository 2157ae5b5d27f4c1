#include "mbc/controller_service/state_check.h"

#include <cmath>

namespace mbc {

namespace {

struct RejectionEntry {
  const char* name;
  const char* text;
};

// One row per StateRejection, in its order.
constexpr RejectionEntry kRejections[kNumStateRejections] = {
    {"undecodable", "does not decode (wrong type or size)"},
    {"corrupted", "crc32 does not match (corrupted on the way)"},
    {"other_run", "from another run"},
    {"out_of_order", "seq not above the last accepted one"},
    {"bad_time", "time stamp negative, not increasing or inconsistent with seq"},
    {"invalid", "a value not finite or out of range"},
};

const RejectionEntry* Entry(StateRejection r) {
  const int i = index(r);
  return i >= 0 && i < kNumStateRejections ? &kRejections[i] : nullptr;
}

}  // namespace

const char* name(StateRejection r) {
  const RejectionEntry* e = Entry(r);
  return e != nullptr ? e->name : "unknown";
}

const char* describe(StateRejection r) {
  const RejectionEntry* e = Entry(r);
  return e != nullptr ? e->text : "unknown";
}

StateLimits StateLimits::FromModel(const RobotModel& model) {
  StateLimits l;
  for (int i = 0; i < kNumJoints; ++i) {
    l.q_min(i) = model.joint(i).lower - kJointMargin_rad;
    l.q_max(i) = model.joint(i).upper + kJointMargin_rad;
  }
  return l;
}

StateAcceptor::StateAcceptor(const RobotModel& model, std::int64_t run_id)
    : limits_(StateLimits::FromModel(model)), run_id_(run_id) {}

bool StateAcceptor::Accept(const lcmt_robot_state& s, BalanceInput* input, StateRejection* why,
                           const char** reason) {
  auto reject = [&](StateRejection r, const char* text) {
    *why = r;
    *reason = text;
    return false;
  };
  if (run_id_ != 0 && s.run_id != run_id_) {
    return reject(StateRejection::kOtherRun, "state from another run");
  }
  if (s.seq < 0 || s.seq <= last_seq_) {
    return reject(StateRejection::kOutOfOrder, "state out of order or repeated");
  }
  if (s.utime < 0) return reject(StateRejection::kBadTime, "state time stamp negative");
  if (have_state()) {
    if (s.utime <= last_utime_) {
      return reject(StateRejection::kBadTime, "state time stamp not increasing");
    }
    const std::int64_t dt = s.utime - last_utime_;
    const std::int64_t dseq = s.seq - last_seq_;
    if (dt > kMaxTimeGap_us) {
      return reject(StateRejection::kBadTime, "state time stamp jumps ahead");
    }
    // Compared as doubles: a forged seq near INT64_MAX must not overflow.
    const double per_step = static_cast<double>(dt) / static_cast<double>(dseq);
    if (per_step < kMinStep_us || per_step > kMaxStep_us) {
      return reject(StateRejection::kBadTime, "state seq and time stamp disagree");
    }
  }
  for (int i = 0; i < kNq; ++i) {
    if (!std::isfinite(s.q[i])) return reject(StateRejection::kInvalid, "state not finite");
  }
  for (int i = 0; i < kNv; ++i) {
    if (!std::isfinite(s.v[i])) return reject(StateRejection::kInvalid, "state not finite");
  }
  for (int i = 0; i < 3; ++i) {
    if (std::abs(s.q[i]) > limits_.max_base_position) {
      return reject(StateRejection::kInvalid, "state base position out of range");
    }
    if (std::abs(s.v[i]) > limits_.max_base_speed) {
      return reject(StateRejection::kInvalid, "state base velocity out of range");
    }
    if (std::abs(s.v[3 + i]) > limits_.max_base_rate) {
      return reject(StateRejection::kInvalid, "state base angular velocity out of range");
    }
  }
  for (int i = 0; i < kNumJoints; ++i) {
    const double q = s.q[7 + i];
    if (q < limits_.q_min(i) || q > limits_.q_max(i)) {
      return reject(StateRejection::kInvalid, "state joint angle out of range");
    }
    if (std::abs(s.v[6 + i]) > limits_.max_joint_rate) {
      return reject(StateRejection::kInvalid, "state joint rate out of range");
    }
  }
  for (int f = 0; f < kNumFeet; ++f) {
    if (s.foot_contact[f] != 0 && s.foot_contact[f] != 1) {
      return reject(StateRejection::kInvalid, "state contact flag neither 0 nor 1");
    }
  }
  const double qn =
      std::sqrt(s.q[3] * s.q[3] + s.q[4] * s.q[4] + s.q[5] * s.q[5] + s.q[6] * s.q[6]);
  if (qn < 0.9 || qn > 1.1) return reject(StateRejection::kInvalid, "state quaternion not unit");
  for (int i = 0; i < kNq; ++i) input->q(i) = s.q[i];
  for (int i = 0; i < kNv; ++i) input->v(i) = s.v[i];
  input->contact = {s.foot_contact[0] != 0, s.foot_contact[1] != 0};
  if (run_id_ == 0) run_id_ = s.run_id;
  last_seq_ = s.seq;
  last_utime_ = s.utime;
  return true;
}

}  // namespace mbc
