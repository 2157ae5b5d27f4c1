// SummarizeLog on logs written here: the CoM error is the simulator's CoM
// against the controller's desired point (not the controller's own CoM), and
// the longest command gap is the same as the largest difference of the kept
// command times that the summary computed before (the reference below).
#include "mbc/run/summary.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "log_test_util.h"
#include "mbc/bus/channels.h"
#include "mbc/lcmt_controller_status.hpp"
#include "mbc/lcmt_estimate.hpp"
#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_robot_state.hpp"
#include "mbc/lcmt_sim_truth.hpp"

namespace mbc::run {
namespace {

constexpr std::int64_t kRunId = 77;

class Summary : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::temp_directory_path() /
             ("mbc_summary_" + std::to_string(getpid()) + ".lcm"))
                .string();
    facts_.scenario = "synthetic";
    facts_.run_id = kRunId;
    facts_.duration_s = 1.0;
  }
  void TearDown() override { std::filesystem::remove(path_); }

  static lcmt_robot_state State(std::int64_t k) {
    lcmt_robot_state s{};
    s.utime = k * 1000;
    s.run_id = kRunId;
    s.seq = k;
    s.q[3] = 1;  // identity base orientation
    return s;
  }
  static lcmt_joint_command Command(std::int64_t k) {
    lcmt_joint_command c{};
    c.utime = k * 1000;
    c.run_id = kRunId;
    c.seq = k;
    return c;
  }
  nlohmann::json Summarize() {
    const RobotModel model = RobotModel::Default();
    return SummarizeLog(model, path_, facts_);
  }

  std::string path_;
  RunFacts facts_;
};

TEST_F(Summary, ComErrorIsTheTruthsComAgainstTheDesiredPoint) {
  {
    mbc::testing::LogWriter w(path_);
    for (std::int64_t k = 0; k < 10; ++k) {
      lcmt_sim_truth t{};
      t.utime = k * 1000;
      t.run_id = kRunId;
      t.seq = k;
      t.trunk_height = 1.0;
      // The truth's CoM: 3 cm forward and k cm sideways of the desired point (0.1, 0.2).
      t.com[0] = 0.1 + 0.03;
      t.com[1] = 0.2 + 0.01 * static_cast<double>(k);
      t.com[2] = 0.9;
      lcmt_controller_status st{};
      st.utime = k * 1000;
      st.run_id = kRunId;
      st.seq = k;
      st.support =
          k == 0 ? lcmt_controller_status::SUPPORT_NONE : lcmt_controller_status::SUPPORT_DOUBLE;
      // Step 9 answered with zero torque: no intent, whatever com_desired says.
      st.mode = k == 9 ? lcmt_joint_command::MODE_ZERO : lcmt_joint_command::MODE_BALANCE;
      st.com_desired[0] = 0.1;
      st.com_desired[1] = 0.2;
      // The controller believes it is exactly there, and 1 m off in z:
      // neither counts.
      st.com[0] = 0.1;
      st.com[1] = 0.2;
      st.com[2] = 1.9;
      // Truth and status reach the log in either order; the state of step 8
      // has a status but no truth.
      const std::int64_t us = k * 1000 + 100;
      if (k % 2 == 0 && k != 8) {
        w.Write(bus::kSimTruthChannel, us, t);
        w.Write(bus::kControllerStatusChannel, us + 1, st);
      } else if (k != 8) {
        w.Write(bus::kControllerStatusChannel, us, st);
        w.Write(bus::kSimTruthChannel, us + 1, t);
      } else {
        w.Write(bus::kControllerStatusChannel, us, st);
      }
    }
  }
  const nlohmann::json s = Summarize();
  // Graded steps 1..7 (step 0 has no support, step 8 no truth, step 9 zero
  // torque): the error is hypot(0.03, 0.01 k), largest and last at k = 7.
  EXPECT_NEAR(s["max_com_error_m"].get<double>(), std::hypot(0.03, 0.07), 1e-12);
  EXPECT_NEAR(s["final_com_error_m"].get<double>(), std::hypot(0.03, 0.07), 1e-12);
  const std::vector<double> initial = s["initial_com_m"].get<std::vector<double>>();
  ASSERT_EQ(initial.size(), 3u);
  EXPECT_NEAR(initial[0], 0.13, 1e-12);
  EXPECT_NEAR(initial[1], 0.21, 1e-12);
  EXPECT_NEAR(initial[2], 0.9, 1e-12);
}

TEST_F(Summary, ComErrorPairsAStatusWithItsTruthWhenItComesAfterLaterTruths) {
  // A controller preempted between its command and its status: each status
  // reaches the log two truths late. Every state is still graded against its
  // own truth (the error of step k is k mm), so the largest is step 9's.
  {
    mbc::testing::LogWriter w(path_);
    std::vector<lcmt_controller_status> pending;
    for (std::int64_t k = 0; k < 10; ++k) {
      lcmt_sim_truth t{};
      t.utime = k * 1000;
      t.run_id = kRunId;
      t.seq = k;
      t.trunk_height = 1.0;
      t.com[0] = 0.001 * static_cast<double>(k);
      t.com[2] = 0.9;
      w.Write(bus::kSimTruthChannel, k * 1000 + 100, t);
      lcmt_controller_status st{};
      st.utime = k * 1000;
      st.run_id = kRunId;
      st.seq = k;
      st.support = lcmt_controller_status::SUPPORT_DOUBLE;
      st.mode = lcmt_joint_command::MODE_BALANCE;
      pending.push_back(st);
      if (pending.size() > 2) {
        w.Write(bus::kControllerStatusChannel, k * 1000 + 200, pending.front());
        pending.erase(pending.begin());
      }
    }
    for (const lcmt_controller_status& st : pending) {
      w.Write(bus::kControllerStatusChannel, 10'000'000 + st.seq, st);
    }
  }
  const nlohmann::json s = Summarize();
  EXPECT_NEAR(s["max_com_error_m"].get<double>(), 0.009, 1e-12);
  EXPECT_NEAR(s["final_com_error_m"].get<double>(), 0.009, 1e-12);
  const std::vector<double> initial = s["initial_com_m"].get<std::vector<double>>();
  ASSERT_EQ(initial.size(), 3u);
  EXPECT_NEAR(initial[0], 0.0, 1e-12);
}

TEST_F(Summary, CommandGapIsUnchangedOnALogWithGaps) {
  std::vector<std::int64_t> command_us;  // what the summary used to keep
  std::int64_t last_state_us = -1;
  {
    mbc::testing::LogWriter w(path_);
    auto command = [&](std::int64_t k, std::int64_t us) {
      w.Write(bus::kCommandChannel, us, Command(k));
      command_us.push_back(us);
    };
    for (std::int64_t k = 0; k < 1000; ++k) {
      const std::int64_t us = 1'000'000 + k * 1000;
      w.Write(bus::kStateChannel, us, State(k));
      last_state_us = us;
      // The controller is silent for states 400..449 (a 51 ms gap), and
      // answers states 700..702 late, all at once, after state 703 arrived.
      if (k >= 400 && k < 450) continue;
      if (k >= 700 && k < 703) continue;
      if (k == 703) {
        for (std::int64_t j = 700; j <= 703; ++j) command(j, us + 300);
        continue;
      }
      // The last state's answer is logged with the state's own time stamp.
      command(k, k == 999 ? us : us + 300);
    }
    // After a 200 ms silence that is only the controller waiting to be
    // stopped, more commands.
    command(1000, last_state_us + 200'000);
    command(1001, last_state_us + 201'000);
    // A message of another run and an undecodable one change nothing.
    lcmt_joint_command other = Command(5);
    other.run_id = kRunId + 1;
    w.Write(bus::kCommandChannel, last_state_us + 900'000, other);
    const std::uint8_t junk[3] = {1, 2, 3};
    w.Raw(bus::kCommandChannel, last_state_us + 950'000, junk, sizeof(junk));
  }
  // The reference: the former computation over every command time.
  std::int64_t expected_us = 0;
  for (std::size_t i = 1; i < command_us.size() && command_us[i] <= last_state_us; ++i) {
    expected_us = std::max(expected_us, command_us[i] - command_us[i - 1]);
  }
  ASSERT_EQ(expected_us, 51'000);  // the silence, not the 200 ms after the end
  const nlohmann::json s = Summarize();
  EXPECT_DOUBLE_EQ(s["max_command_gap_s"].get<double>(), static_cast<double>(expected_us) * 1e-6);
  EXPECT_EQ(s["log"]["commands"].get<std::int64_t>(), static_cast<std::int64_t>(command_us.size()));
  EXPECT_EQ(s["log"]["other_runs"].get<std::int64_t>(), 1);
  EXPECT_EQ(s["log"]["undecodable"].get<std::int64_t>(), 1);
}

TEST_F(Summary, NoStateMeansNoCommandGap) {
  {
    mbc::testing::LogWriter w(path_);
    for (std::int64_t k = 0; k < 5; ++k) w.Write(bus::kCommandChannel, k * 100'000, Command(k));
  }
  EXPECT_DOUBLE_EQ(Summarize()["max_command_gap_s"].get<double>(), 0.0);
}

TEST_F(Summary, EstimationIsGradedAgainstTheStateAndTheTruthBySeq) {
  constexpr double kDeg = M_PI / 180.0;
  {
    mbc::testing::LogWriter w(path_);
    for (std::int64_t k = 0; k < 5; ++k) {
      lcmt_robot_state s = State(k);
      s.q[0] = 0.5;
      s.q[1] = -0.2;
      s.q[2] = 0.9;
      s.v[0] = 0.1;
      lcmt_sim_truth t{};
      t.utime = k * 1000;
      t.run_id = kRunId;
      t.seq = k;
      t.trunk_height = 1.0;
      t.foot_loaded[0] = k >= 1;  // the left foot lands at step 1, the right never
      lcmt_estimate e{};
      e.utime = k * 1000;
      e.run_id = kRunId;
      e.seq = k;
      e.healthy = 1;
      // Another origin (1, 2, 3) m away, and a drift of 1 mm per step along x.
      e.base_q[0] = s.q[0] + 1 + 0.001 * static_cast<double>(k);
      e.base_q[1] = s.q[1] + 2;
      e.base_q[2] = s.q[2] + 3;
      // Turned 2 deg about z at step 2, 1 deg about x at step 3.
      const double half = (k == 2 ? 2 : k == 3 ? 1 : 0) * kDeg / 2;
      e.base_q[3] = std::cos(half);
      e.base_q[4] = k == 3 ? std::sin(half) : 0;
      e.base_q[6] = k == 2 ? std::sin(half) : 0;
      // Velocity 5 cm/s off at steps 0 and 1.
      e.base_v[0] = s.v[0] + (k <= 1 ? 0.03 : 0);
      e.base_v[1] = k <= 1 ? 0.04 : 0;
      e.contact[0] = k >= 3;  // 2 ms after the truth
      e.contact[1] = k == 2;  // a false contact of one sample
      // The estimate of step 4 never reaches the log: that step is not graded.
      const std::int64_t us = k * 1000 + 100;
      w.Write(bus::kSimTruthChannel, us, t);
      if (k != 4) w.Write(bus::kEstimateChannel, us + 1, e);
      w.Write(bus::kStateChannel, us + 2, s);  // after its estimate: paired by seq
    }
  }
  const nlohmann::json s = Summarize();
  ASSERT_TRUE(s.contains("estimation")) << s.dump();
  const nlohmann::json& e = s["estimation"];
  EXPECT_EQ(e["samples"].get<int>(), 4);
  EXPECT_EQ(e["unhealthy_samples"].get<int>(), 0);
  EXPECT_NEAR(e["base_velocity_rmse_m_s"].get<double>(), std::sqrt(2 * 0.05 * 0.05 / 4), 1e-12);
  EXPECT_NEAR(e["base_velocity_max_error_m_s"].get<double>(), 0.05, 1e-12);
  EXPECT_NEAR(e["roll_pitch_error_max_deg"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(e["roll_pitch_error_rms_deg"].get<double>(), 0.5, 1e-9);
  EXPECT_NEAR(e["yaw_error_max_deg"].get<double>(), 2.0, 1e-9);
  EXPECT_NEAR(e["yaw_error_final_deg"].get<double>(), 0.0, 1e-9);
  // 3 mm in the 3 ms from step 0 to step 3: 60 m per minute.
  EXPECT_NEAR(e["position_drift_max_m"].get<double>(), 0.003, 1e-12);
  EXPECT_NEAR(e["position_drift_m_per_min"].get<double>(), 60.0, 1e-6);
  EXPECT_EQ(e["contact_onsets"].get<int>(), 1);
  EXPECT_EQ(e["contact_onsets_detected"].get<int>(), 1);
  EXPECT_NEAR(e["contact_delay_mean_ms"].get<double>(), 2.0, 1e-9);
  EXPECT_NEAR(e["contact_delay_max_ms"].get<double>(), 2.0, 1e-9);
  EXPECT_EQ(e["false_contacts"].get<int>(), 1);
  EXPECT_EQ(e["false_contact_samples"].get<int>(), 1);
}

TEST_F(Summary, NoEstimationWithoutAnEstimate) {
  {
    mbc::testing::LogWriter w(path_);
    for (std::int64_t k = 0; k < 3; ++k) w.Write(bus::kStateChannel, k * 1000, State(k));
  }
  EXPECT_FALSE(Summarize().contains("estimation"));
}

}  // namespace
}  // namespace mbc::run
