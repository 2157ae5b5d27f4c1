#pragma once

// Seeded random contents for every message type, for round-trip tests.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "mbc/lcmt_controller_status.hpp"
#include "mbc/lcmt_estimate.hpp"
#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_push_request.hpp"
#include "mbc/lcmt_robot_state.hpp"
#include "mbc/lcmt_sensors.hpp"
#include "mbc/lcmt_sim_truth.hpp"
#include "mbc/lcmt_text_status.hpp"

namespace mbc::testing {

class Filler {
 public:
  explicit Filler(std::uint32_t seed) : rng_(seed) {}
  double D() { return std::uniform_real_distribution<double>(-1e3, 1e3)(rng_); }
  std::int64_t I() {
    return std::uniform_int_distribution<std::int64_t>(INT64_MIN, INT64_MAX)(rng_);
  }
  bool B() { return (rng_() & 1) != 0; }
  std::string S() {
    std::string s(rng_() % 40, ' ');
    for (char& c : s) c = static_cast<char>('a' + rng_() % 26);
    return s;
  }
  template <class T, size_t N>
  void Fill(T (&a)[N]) {
    for (auto& x : a) Fill(x);
  }
  void Fill(double& x) { x = D(); }
  void Fill(float& x) { x = static_cast<float>(D()); }
  void Fill(int8_t& x) { x = static_cast<int8_t>(I()); }
  void Fill(int16_t& x) { x = static_cast<int16_t>(I()); }
  void Fill(int32_t& x) { x = static_cast<int32_t>(I()); }
  void Fill(int64_t& x) { x = I(); }
  void Fill(bool& x) { x = B(); }
  void Fill(std::string& x) { x = S(); }

  void Fill(lcmt_robot_state& m) {
    Fill(m.utime);
    Fill(m.run_id);
    Fill(m.seq);
    Fill(m.q);
    Fill(m.v);
    Fill(m.foot_contact);
    Fill(m.crc32);
  }
  void Fill(lcmt_joint_command& m) {
    Fill(m.utime);
    Fill(m.run_id);
    Fill(m.seq);
    Fill(m.tau);
    Fill(m.mode);
    Fill(m.crc32);
  }
  void Fill(lcmt_push_request& m) {
    Fill(m.utime);
    Fill(m.run_id);
    Fill(m.push_id);
    Fill(m.body);
    Fill(m.point);
    Fill(m.force);
    Fill(m.start_time);
    Fill(m.duration);
  }
  void Fill(lcmt_controller_status& m) {
    Fill(m.utime);
    Fill(m.run_id);
    Fill(m.seq);
    Fill(m.tick);
    Fill(m.mode);
    Fill(m.support);
    Fill(m.solver_status);
    Fill(m.fault_flags);
    Fill(m.com);
    Fill(m.com_velocity);
    Fill(m.com_desired);
    Fill(m.ldot_desired);
    Fill(m.kdot_desired);
    Fill(m.ldot_admissible);
    Fill(m.kdot_admissible);
    Fill(m.foot_force);
    Fill(m.foot_cop);
    Fill(m.foot_normal_moment);
    Fill(m.tick_compute_us);
    Fill(m.deadline_misses);
    Fill(m.states_rejected);
    Fill(m.solver_fallbacks);
    Fill(m.states_rejected_by);
  }
  void Fill(lcmt_sim_truth& m) {
    Fill(m.utime);
    Fill(m.run_id);
    Fill(m.seq);
    Fill(m.foot_wrench);
    Fill(m.foot_cop);
    Fill(m.foot_loaded);
    Fill(m.foot_slip);
    Fill(m.plate_position);
    Fill(m.plate_quaternion);
    Fill(m.plate_velocity);
    Fill(m.com);
    Fill(m.com_velocity);
    Fill(m.trunk_height);
    Fill(m.push_force);
    Fill(m.push_point);
    Fill(m.other_contact);
    Fill(m.other_contact_link);
    Fill(m.energy);
  }
  void Fill(lcmt_sensors& m) {
    Fill(m.utime);
    Fill(m.run_id);
    Fill(m.seq);
    Fill(m.gyro);
    Fill(m.accelerometer);
    Fill(m.joint_position);
    Fill(m.joint_velocity);
    Fill(m.ankle_wrench);
    Fill(m.crc32);
  }
  void Fill(lcmt_estimate& m) {
    Fill(m.utime);
    Fill(m.run_id);
    Fill(m.seq);
    Fill(m.base_q);
    Fill(m.base_v);
    Fill(m.contact);
    Fill(m.healthy);
    Fill(m.faults);
    Fill(m.nis);
    Fill(m.variance);
    Fill(m.rejected_inputs);
    Fill(m.gated_updates);
  }
  void Fill(lcmt_text_status& m) {
    Fill(m.utime);
    Fill(m.run_id);
    Fill(m.source);
    Fill(m.level);
    Fill(m.code);
    Fill(m.text);
  }

 private:
  std::mt19937 rng_;
};

template <class Msg>
std::vector<std::uint8_t> Encode(const Msg& m) {
  std::vector<std::uint8_t> buf(m.getEncodedSize());
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

}  // namespace mbc::testing
