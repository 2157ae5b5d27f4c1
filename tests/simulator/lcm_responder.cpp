// A trivial controller for tests and benchmarks: answers every MBC_STATE with
// joint PD torques holding the first state's joint angles. Prints one JSON
// line at the end: states received, whether their seq numbers were
// consecutive, and the first/last seq. Options: --kp, --kd, --nan-at SEQ
// (send a NaN torque once in answer to that seq, then the real one),
// --idle-exit S (exit after S seconds without a state, counted from the
// first state; before it, after 60 s), --push-at SEQ with
// --push-body NAME (publish one MBC_PUSH of 50 N along x for 20 ms),
// --stop-after SEQ (answer no state after SEQ), --garbage-at SEQ (also send a
// message of another type on MBC_COMMAND), --delay-us N (answer N us late),
// --bad KIND@SEQ (repeatable: also send a bad command with that state's
// answer; KIND is nan, over_limit, mode, future, time, corrupt, unsealed,
// old (the previous answer again, after this one), repeat (another answer
// to this state, after this one), copy (this answer twice) or push_garbage
// (a state on MBC_PUSH)), --torque-at SEQ:JOINT:TAU (answer that state and
// every later one with TAU on JOINT and zero elsewhere). Torques are clamped to the URDF's effort
// limits; commands carry their crc32 (bus/seal.h). --ready-file PATH: create PATH once subscribed
// (from then on no state is missed).
#include <lcm/lcm-cpp.hpp>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "mbc/bus/seal.h"
#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_push_request.hpp"
#include "mbc/lcmt_robot_state.hpp"

namespace {

// models/biped.urdf's effort limits in model order (hip yaw, hip roll, hip
// pitch, knee, ankle pitch, ankle roll; left then right) [N m].
constexpr double kEffort[12] = {80, 150, 150, 200, 120, 80, 80, 150, 150, 200, 120, 80};

struct Responder {
  lcm::LCM* lcm = nullptr;
  std::vector<std::pair<std::string, long>> bad;  // (kind, seq)
  long torque_at = -1;
  int torque_joint = 0;
  double torque_value = 0;
  mbc::lcmt_joint_command previous{};
  bool have_previous = false;

  void Send(mbc::lcmt_joint_command* c, bool seal = true, bool corrupt = false) {
    std::uint8_t buf[512];
    int n = seal ? mbc::bus::EncodeSealed(c, buf, sizeof(buf)) : c->encode(buf, 0, sizeof(buf));
    if (n <= 0) return;
    if (corrupt) buf[40] ^= 0x10;  // inside tau
    lcm->publish("MBC_COMMAND", buf, static_cast<unsigned>(n));
  }
  bool Bad(const std::string& kind, long seq) const {
    for (const auto& b : bad) {
      if (b.first == kind && b.second == seq) return true;
    }
    return false;
  }
  double kp = 500.0, kd = 5.0;
  long nan_at = -1;
  long push_at = -1;
  long stop_after = -1;
  long garbage_at = -1;
  long delay_us = 0;
  std::string push_body = "torso";
  bool have_ref = false;
  double q_ref[12] = {};
  long count = 0, first = -1, last = -1;
  bool consecutive = true;

  void OnState(const lcm::ReceiveBuffer*, const std::string&, const mbc::lcmt_robot_state* s) {
    if (!have_ref) {
      for (int i = 0; i < 12; ++i) q_ref[i] = s->q[7 + i];
      have_ref = true;
      first = s->seq;
    } else if (s->seq != last + 1) {
      consecutive = false;
    }
    last = s->seq;
    ++count;
    if (stop_after >= 0 && s->seq > stop_after) return;
    mbc::lcmt_joint_command c{};
    c.utime = s->utime;
    c.run_id = s->run_id;
    c.seq = s->seq;
    c.mode = mbc::lcmt_joint_command::MODE_BALANCE;
    if (s->seq == push_at) {
      mbc::lcmt_push_request p{};
      p.utime = s->utime;
      p.run_id = s->run_id;
      p.push_id = 7;
      p.body = push_body;
      p.force[0] = 50.0;
      p.start_time = -1.0;
      p.duration = 0.02;
      lcm->publish("MBC_PUSH", &p);
    }
    if (s->seq == garbage_at) lcm->publish("MBC_COMMAND", s);  // wrong type
    if (delay_us > 0) usleep(static_cast<useconds_t>(delay_us));
    if (s->seq == nan_at) {
      for (int i = 0; i < 12; ++i) c.tau[i] = 0.0;
      c.tau[3] = std::nan("");
      Send(&c);
    }
    for (int i = 0; i < 12; ++i) {
      const double t = kp * (q_ref[i] - s->q[7 + i]) - kd * s->v[6 + i];
      c.tau[i] = std::max(-kEffort[i], std::min(kEffort[i], t));
    }
    if (torque_at >= 0 && s->seq >= torque_at) {
      for (int i = 0; i < 12; ++i) c.tau[i] = 0;
      c.tau[torque_joint] = torque_value;
    }
    const long k = s->seq;
    mbc::lcmt_joint_command b = c;
    if (Bad("nan", k)) {
      b.tau[0] = std::nan("");
      Send(&b);
      b = c;
    }
    if (Bad("over_limit", k)) {
      b.tau[3] = 1.5 * kEffort[3];
      Send(&b);
      b = c;
    }
    if (Bad("mode", k)) {
      b.mode = 7;
      Send(&b);
      b = c;
    }
    if (Bad("future", k)) {
      b.seq = k + 5;
      b.utime = s->utime + 5000;
      Send(&b);
      b = c;
    }
    if (Bad("time", k)) {
      b.utime = s->utime + 1;
      Send(&b);
      b = c;
    }
    if (Bad("corrupt", k)) {
      Send(&b, true, true);
      b = c;
    }
    if (Bad("unsealed", k)) {
      b.crc32 = 0;
      Send(&b, false);
      b = c;
    }
    if (Bad("push_garbage", k)) lcm->publish("MBC_PUSH", s);  // wrong type
    Send(&c);
    if (Bad("repeat", k)) {  // another answer to the same state
      b.tau[0] = c.tau[0] > 0 ? c.tau[0] - 1.0 : c.tau[0] + 1.0;
      Send(&b);
      b = c;
    }
    if (Bad("copy", k)) Send(&c);  // the same answer again
    if (Bad("old", k) && have_previous) Send(&previous);
    previous = c;
    have_previous = true;
  }
};

}  // namespace

int main(int argc, char** argv) {
  Responder r;
  double idle_exit = 3.0;
  std::string url, ready_file;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--kp"))
      r.kp = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--kd"))
      r.kd = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--nan-at"))
      r.nan_at = std::atol(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--garbage-at"))
      r.garbage_at = std::atol(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--delay-us"))
      r.delay_us = std::atol(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--stop-after"))
      r.stop_after = std::atol(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--push-at"))
      r.push_at = std::atol(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--push-body"))
      r.push_body = argv[i + 1];
    else if (!std::strcmp(argv[i], "--idle-exit"))
      idle_exit = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--lcm-url"))
      url = argv[i + 1];
    else if (!std::strcmp(argv[i], "--ready-file"))
      ready_file = argv[i + 1];
    else if (!std::strcmp(argv[i], "--bad")) {
      const std::string spec = argv[i + 1];
      const std::size_t at = spec.find('@');
      if (at == std::string::npos) return 2;
      r.bad.emplace_back(spec.substr(0, at), std::atol(spec.c_str() + at + 1));
    } else if (!std::strcmp(argv[i], "--torque-at")) {
      if (std::sscanf(argv[i + 1], "%ld:%d:%lf", &r.torque_at, &r.torque_joint, &r.torque_value) !=
              3 ||
          r.torque_joint < 0 || r.torque_joint >= 12) {
        return 2;
      }
    }
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) return 2;
  r.lcm = &lcm;
  lcm.subscribe("MBC_STATE", &Responder::OnState, &r);
  if (!ready_file.empty()) {
    std::FILE* f = std::fopen(ready_file.c_str(), "w");
    if (f == nullptr) return 2;
    std::fclose(f);
  }
  // The idle time counts from the first state: before it, the simulator may
  // still be starting (slowly, on a loaded machine); 60 s at most.
  const int idle_ms = static_cast<int>(idle_exit * 1000);
  int idle = 0;
  while (r.count > 0 ? idle < idle_ms : idle < 60000) {
    const int rc = lcm.handleTimeout(100);
    if (rc < 0) break;
    idle = rc == 0 ? idle + 100 : 0;
  }
  std::printf("{\"states\": %ld, \"consecutive\": %s, \"first_seq\": %ld, \"last_seq\": %ld}\n",
              r.count, r.consecutive ? "true" : "false", r.first, r.last);
  return 0;
}
