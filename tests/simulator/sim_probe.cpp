// Development probe (not a test): stands the biped with joint PD and prints.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include "mbc/simulator/simulator.h"
using namespace mbc::sim;
int main(int argc, char** argv) {
  SimConfig c;
  if (argc > 1) ParseIntegratorKind(argv[1], &c.integrator);
  if (argc > 2) c.accuracy = atof(argv[2]);
  if (argc > 3) c.plates[0].pitch_deg = atof(argv[3]), c.plates[1].pitch_deg = -atof(argv[3]);
  double T = argc > 4 ? atof(argv[4]) : 1.0;
  double kp = argc > 5 ? atof(argv[5]) : 500, kd = argc > 6 ? atof(argv[6]) : 4;
  Simulator s(c);
  if (getenv("PUSH")) { LinkPush p; p.link = "torso"; p.at_com = true; p.force_W = {120, 0, 0}; p.start_s = 1.0; p.duration_s = 0.1; s.SchedulePushOnLink(p, nullptr); }
  RobotState st; s.GetRobotState(&st);
  auto q0 = st.q;
  printf("z0 %.4f q:", st.q[2]); for (int i = 7; i < 19; ++i) printf(" %.3f", st.q[i]); printf("\n");
  auto t0 = std::chrono::steady_clock::now();
  SimTruth tr;
  while (s.time() < T) {
    s.GetRobotState(&st);
    double tau[12];
    for (int i = 0; i < 12; ++i) tau[i] = kp * (q0[7 + i] - st.q[7 + i]) - kd * st.v[6 + i];
    s.SetJointTorques(tau, 12);
    if (getenv("TRACE") && s.steps() % 50 == 0) { s.GetTruth(&tr); printf("%.3f h %.4f\n", s.time(), tr.trunk_height); }
    if (!s.Step()) { printf("failed at %.4f\n", s.time()); break; }
  }
  double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.GetRobotState(&st); s.GetTruth(&tr);
  printf("t %.3f wall %.3f rtf %.2f z %.4f pen %.5f %.5f slip %.6f %.6f fz %.1f %.1f other %d\n", s.time(), wall, s.time() / wall, st.q[2],
         s.SolePenetration(0), s.SolePenetration(1), tr.foot_slip[0], tr.foot_slip[1], tr.foot_wrench[0][5], tr.foot_wrench[1][5], tr.other_contact);
}
