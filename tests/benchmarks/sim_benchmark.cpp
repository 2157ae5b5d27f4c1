// Real-time factor of the simulator: the biped standing on its plates with a
// joint-PD responder answering every state in lockstep, 1 kHz control period.
//   in-process:  BM_Standing/<integrator>/<plates>   (counter rtf = sim s per wall s)
//   over LCM:    BM_LockstepOverLcm   (mbc-sim + responder in a private netns)
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "mbc/process/spawn.h"
#include "mbc/simulator/simulator.h"

namespace {

using mbc::sim::IntegratorKind;

void Standing(benchmark::State& bm, IntegratorKind kind, double accuracy, double pitch_deg) {
  mbc::sim::SimConfig c;
  c.integrator = kind;
  c.accuracy = accuracy;
  c.plates[0].pitch_deg = pitch_deg;
  c.plates[1].pitch_deg = -pitch_deg;
  mbc::sim::Simulator sim(c);
  mbc::sim::RobotState ref, s;
  sim.GetRobotState(&ref);
  double tau[mbc::sim::kNumJoints];
  for (auto _ : bm) {
    sim.GetRobotState(&s);
    for (int i = 0; i < mbc::sim::kNumJoints; ++i) {
      tau[i] = 500.0 * (ref.q[7 + i] - s.q[7 + i]) - 5.0 * s.v[6 + i];
    }
    sim.SetJointTorques(tau, mbc::sim::kNumJoints);
    if (!sim.Step()) {
      bm.SkipWithError("integration failed");
      break;
    }
  }
  mbc::sim::SimTruth t;
  sim.GetTruth(&t);
  if (t.other_contact) bm.SkipWithError("the robot fell: the measurement is not of standing");
  bm.counters["rtf"] = benchmark::Counter(sim.time(), benchmark::Counter::kIsRate);
  bm.counters["sim_s"] = sim.time();
}

void RegisterStanding() {
  struct Case {
    const char* name;
    IntegratorKind kind;
    double accuracy;
  };
  const Case cases[] = {{"rk3/1e-3", IntegratorKind::kRungeKutta3, 1e-3},
                        {"rk3/1e-2", IntegratorKind::kRungeKutta3, 1e-2},
                        {"rk3/1e-4", IntegratorKind::kRungeKutta3, 1e-4},
                        {"rk-merson/1e-3", IntegratorKind::kRungeKuttaMerson, 1e-3},
                        {"semi-explicit-euler2/1e-3", IntegratorKind::kSemiExplicitEuler2, 1e-3},
                        {"cpodes/1e-3", IntegratorKind::kCPodes, 1e-3}};
  for (const Case& c : cases) {
    for (double pitch : {0.0, 10.0}) {
      const std::string name =
          std::string("BM_Standing/") + c.name + (pitch == 0.0 ? "/flat" : "/pitched10");
      benchmark::RegisterBenchmark(name.c_str(), Standing, c.kind, c.accuracy, pitch)
          ->Iterations(3000)
          ->Unit(benchmark::kMicrosecond);
    }
  }
}

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// mbc-sim and the PD responder over udpm LCM inside a private network
// namespace; the time is mbc-sim's own wall time for a 3 s run.
void LockstepOverLcm(benchmark::State& bm) {
  mbc::process::SpawnOptions quiet;
  quiet.stderr_to = mbc::process::Redirect::Null();
  if (mbc::process::Run({"unshare", "-rn", "true"}, quiet) != 0) {
    bm.SkipWithError("unshare -rn unavailable");
    return;
  }
  const std::string bin = MBC_BINARY_DIR;
  const std::string summary = "/tmp/mbc_sim_benchmark_summary.json";
  double rtf = 0.0;
  for (auto _ : bm) {
    const std::string cmd =
        "unshare -rn sh -c 'ip link set lo up && ip route add 224.0.0.0/4 dev lo && " + bin +
        "/tests/simulator/lcm_responder --idle-exit 0.5 > /dev/null & sleep 0.3; " + bin +
        "/simulator/mbc-sim " MBC_CONFIG_DIR
        "/scenarios/forward-push.yaml --duration 3 "
        "--summary " +
        summary + " 2> /dev/null; wait'";
    if (mbc::process::Run({"sh", "-c", cmd}) != 0) {
      bm.SkipWithError("mbc-sim run failed");
      return;
    }
    const nlohmann::json j = nlohmann::json::parse(Read(summary));
    bm.SetIterationTime(j["wall_time_s"].get<double>());
    rtf = j["realtime_factor"].get<double>();
  }
  bm.counters["rtf"] = rtf;
  std::remove(summary.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  RegisterStanding();
  benchmark::RegisterBenchmark("BM_LockstepOverLcm", LockstepOverLcm)
      ->UseManualTime()
      ->Iterations(2)
      ->Unit(benchmark::kMillisecond);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
