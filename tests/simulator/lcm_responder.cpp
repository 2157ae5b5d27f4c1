// A trivial controller for tests and benchmarks: answers every MBC_STATE with
// joint PD torques holding the first state's joint angles. Prints one JSON
// line at the end: states received, whether their seq numbers were
// consecutive, and the first/last seq. Options: --kp, --kd, --nan-at SEQ
// (send a NaN torque once in answer to that seq, then the real one),
// --idle-exit S (exit after S seconds without a state), --push-at SEQ with
// --push-body NAME (publish one MBC_PUSH of 50 N along x for 20 ms),
// --stop-after SEQ (answer no state after SEQ), --garbage-at SEQ (also send a
// message of another type on MBC_COMMAND), --delay-us N (answer N us late).
#include <lcm/lcm-cpp.hpp>

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_push_request.hpp"
#include "mbc/lcmt_robot_state.hpp"

namespace {

struct Responder {
  lcm::LCM* lcm = nullptr;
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
      lcm->publish("MBC_COMMAND", &c);
    }
    for (int i = 0; i < 12; ++i) c.tau[i] = kp * (q_ref[i] - s->q[7 + i]) - kd * s->v[6 + i];
    lcm->publish("MBC_COMMAND", &c);
  }
};

}  // namespace

int main(int argc, char** argv) {
  Responder r;
  double idle_exit = 3.0;
  std::string url;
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
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) return 2;
  r.lcm = &lcm;
  lcm.subscribe("MBC_STATE", &Responder::OnState, &r);
  const int idle_ms = static_cast<int>(idle_exit * 1000);
  int idle = 0;
  while (idle < idle_ms) {
    const int rc = lcm.handleTimeout(100);
    if (rc < 0) break;
    idle = rc == 0 ? idle + 100 : 0;
  }
  std::printf("{\"states\": %ld, \"consecutive\": %s, \"first_seq\": %ld, \"last_seq\": %ld}\n",
              r.count, r.consecutive ? "true" : "false", r.first, r.last);
  return 0;
}
