// ControllerService without its I/O thread, over memq:// in this process:
// each sim-clock state is answered inside lcm.handle() with one command (the
// balance tick's torques, as a direct call computes them), a bad state with
// damping on the last good state's rates, another run's state not at all;
// every rejection is counted by reason, and the command-stream hash is the
// FNV-1a of the commands that came out.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include "controller_peer.h"
#include "mbc/bus/channels.h"
#include "mbc/bus/inbox.h"
#include "mbc/bus/seal.h"
#include "mbc/controller/balance_controller.h"
#include "mbc/controller/balance_params.h"
#include "mbc/controller/robot_model.h"
#include "mbc/controller_service/controller_service.h"
#include "mbc/estimator/estimator.h"
#include "mbc/estimator/estimator_params.h"
#include "mbc/lcmt_controller_status.hpp"
#include "mbc/lcmt_estimate.hpp"
#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_robot_state.hpp"
#include "mbc/lcmt_sensors.hpp"
#include "mbc/lcmt_text_status.hpp"

namespace mbc {
namespace {

constexpr std::int64_t kRunId = 77;

/// The test's side of the memq:// LCM: publishes states, collects what comes back.
struct Peer : mbc::testing::ControllerPeer {
  Peer() : ControllerPeer("memq://") {}
  /// Handles the queue until it is empty (the answers are queued by the
  /// controller's handler while the state is handled).
  void Drain() {
    while (lcm.handleTimeout(0) > 0) {
    }
  }
  /// Publishes a state with its crc32, as mbc-sim does, and handles the queue.
  void Send(lcmt_robot_state s) {
    ASSERT_TRUE(PublishState(s));
    Drain();
  }
};

/// Standing on both feet; joint rates that grow with seq (so that damping
/// has something to damp).
lcmt_robot_state Standing(std::int64_t seq) {
  lcmt_robot_state s{};
  const double q[kNq] = {0,   0,    0.85, 1, 0, 0,    0,   0,    0, -0.3,
                         0.6, -0.3, 0,    0, 0, -0.3, 0.6, -0.3, 0};
  for (int i = 0; i < kNq; ++i) s.q[i] = q[i];
  for (int i = 0; i < kNumJoints; ++i) s.v[6 + i] = 0.01 * static_cast<double>((i + 1) * seq);
  s.seq = seq;
  s.utime = 1000 * (seq + 1);
  s.run_id = kRunId;
  s.foot_contact[0] = s.foot_contact[1] = 1;
  return s;
}

/// FNV-1a over seq, mode and the torques of the commands `which`, in that
/// order: the command-stream hash, computed here from what came out.
std::uint64_t StreamHash(const std::vector<lcmt_joint_command>& commands,
                         const std::vector<std::size_t>& which) {
  std::uint64_t h = 14695981039346656037ull;
  auto mix = [&h](const void* p, std::size_t size) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < size; ++i) {
      h ^= b[i];
      h *= 1099511628211ull;
    }
  };
  for (std::size_t i : which) {
    const lcmt_joint_command& c = commands.at(i);
    mix(&c.seq, sizeof(c.seq));
    mix(&c.mode, sizeof(c.mode));
    mix(c.tau, sizeof(c.tau));
  }
  return h;
}

class ControllerServiceInlineTest : public ::testing::Test {
 protected:
  ControllerServiceInlineTest()
      : model_(RobotModel::Default()), params_(LoadBalanceParams(DefaultBalanceParamsPath())) {
    options_.clock = ControllerClock::kSim;
    options_.io_thread = false;
    options_.run_id = kRunId;
    options_.quiet = true;
    options_.friction = {0.8, 0.6};
  }

  /// The balance tick called directly on the accepted states, in order.
  struct Reference {
    BalanceWorkspace ws;
    BalanceInput input;
    JointVector tau = JointVector::Zero();
    Reference(const RobotModel& model, const BalanceParams& params) : ws(model, params) {}
  };
  void Tick(Reference* ref, const lcmt_robot_state& s) const {
    for (int i = 0; i < kNq; ++i) ref->input.q(i) = s.q[i];
    for (int i = 0; i < kNv; ++i) ref->input.v(i) = s.v[i];
    ref->input.contact = {s.foot_contact[0] != 0, s.foot_contact[1] != 0};
    ref->input.friction = options_.friction;
    ComputeBalanceTorques(model_, params_, ref->input, &ref->ws, &ref->tau);
  }

  /// One sensor sample, sealed, to the service; then its answers.
  void SendSensors(lcmt_sensors m) {
    std::uint8_t buf[1024];
    const int n = bus::EncodeSealed(&m, buf, static_cast<int>(sizeof(buf)));
    ASSERT_GT(n, 0);
    peer_.lcm.publish(bus::kSensorsChannel, buf, static_cast<unsigned>(n));
    peer_.Drain();
  }

  const RobotModel model_;
  const BalanceParams params_;
  ControllerServiceOptions options_;
  Peer peer_;
};

TEST_F(ControllerServiceInlineTest, AnswersEachStateInsideHandleAsTheTickComputesIt) {
  ControllerService service(model_, params_, options_, &peer_.lcm);
  service.Start();
  peer_.Drain();
  ASSERT_EQ(peer_.events.size(), 1u);
  EXPECT_NE(peer_.events[0].find("started"), std::string::npos);

  Reference ref(model_, params_);
  for (int k = 0; k < 30; ++k) {
    const lcmt_robot_state s = Standing(k);
    peer_.Send(s);
    // Answered before handle() returned: one command and one status per state.
    ASSERT_EQ(peer_.commands.size(), static_cast<std::size_t>(k + 1));
    ASSERT_EQ(peer_.statuses.size(), static_cast<std::size_t>(k + 1));
    const lcmt_joint_command& c = peer_.commands.back();
    EXPECT_EQ(c.seq, k);
    EXPECT_EQ(c.run_id, kRunId);
    EXPECT_EQ(c.utime, s.utime);
    EXPECT_EQ(c.mode, lcmt_joint_command::MODE_BALANCE);
    Tick(&ref, s);
    for (int i = 0; i < kNumJoints; ++i) EXPECT_EQ(c.tau[i], ref.tau(i)) << "k " << k << " i " << i;
    EXPECT_EQ(peer_.statuses.back().seq, k);
  }
  // The standing robot needs knee torque against gravity.
  EXPECT_GT(std::abs(peer_.commands.back().tau[3]), 5.0);
  EXPECT_EQ(service.counters().states_received.load(), 30);
  EXPECT_EQ(service.counters().commands_sent.load(), 30);
  EXPECT_EQ(service.counters().states_rejected.load(), 0);
}

TEST_F(ControllerServiceInlineTest, BadStatesAreDampedOtherRunsIgnoredAndAllCounted) {
  ControllerService service(model_, params_, options_, &peer_.lcm);
  service.Start();
  for (int k = 0; k < 5; ++k) peer_.Send(Standing(k));
  ASSERT_EQ(peer_.commands.size(), 5u);
  const lcmt_robot_state last_good = Standing(4);

  // A NaN in a joint angle: answered at once with damping on the rates of
  // the last accepted state (not the bad one's), within the limits.
  lcmt_robot_state bad = Standing(5);
  bad.q[9] = std::nan("");
  for (int i = 0; i < kNumJoints; ++i) bad.v[6 + i] = 50.0;
  peer_.Send(bad);
  ASSERT_EQ(peer_.commands.size(), 6u);
  const lcmt_joint_command& damped = peer_.commands.back();
  EXPECT_EQ(damped.seq, 5);
  EXPECT_EQ(damped.mode, lcmt_joint_command::MODE_DAMPING);
  for (int i = 0; i < kNumJoints; ++i) {
    const double lim = model_.joint(i).effort_limit;
    const double expected = std::clamp(-params_.safe_damping * last_good.v[6 + i], -lim, lim);
    EXPECT_DOUBLE_EQ(damped.tau[i], expected) << i;
  }

  // An out-of-order state is damped too; another run's state gets no answer;
  // bytes of another type are undecodable and get none either.
  peer_.Send(Standing(3));
  ASSERT_EQ(peer_.commands.size(), 7u);
  EXPECT_EQ(peer_.commands.back().mode, lcmt_joint_command::MODE_DAMPING);
  lcmt_robot_state other = Standing(6);
  other.run_id = kRunId + 1;
  peer_.Send(other);
  lcmt_joint_command wrong{};
  peer_.lcm.publish(bus::kStateChannel, &wrong);
  peer_.Drain();
  EXPECT_EQ(peer_.commands.size(), 7u);

  // Good states are balanced again at once (lockstep keeps the control state).
  peer_.Send(Standing(6));
  ASSERT_EQ(peer_.commands.size(), 8u);
  EXPECT_EQ(peer_.commands.back().mode, lcmt_joint_command::MODE_BALANCE);

  const ControllerServiceCounters& n = service.counters();
  EXPECT_EQ(n.states_rejected.load(), 4);
  EXPECT_EQ(n.rejected_by[index(StateRejection::kInvalid)].load(), 1);
  EXPECT_EQ(n.rejected_by[index(StateRejection::kOutOfOrder)].load(), 1);
  EXPECT_EQ(n.rejected_by[index(StateRejection::kOtherRun)].load(), 1);
  EXPECT_EQ(n.rejected_by[index(StateRejection::kUndecodable)].load(), 1);
  EXPECT_EQ(n.decode_errors.load(), 1);
  EXPECT_EQ(peer_.statuses.back().states_rejected, 4);
  // The first rejection of each kind is said on the events channel.
  const auto said = [&](const char* part) {
    return std::any_of(peer_.events.begin(), peer_.events.end(),
                       [&](const std::string& e) { return e.find(part) != std::string::npos; });
  };
  EXPECT_TRUE(said("state rejected"));
}

// A joint past its limit (a swing ankle on a robot whose simulator had no
// stops) makes every state refused: the damping goes on on the last accepted
// rates for kDampingRatesMaxAge_s of state time, then gives zero torque
// rather than a constant torque on rates that no longer change.
TEST_F(ControllerServiceInlineTest, DampingOnRatesTooOldIsZeroTorque) {
  ControllerService service(model_, params_, options_, &peer_.lcm);
  service.Start();
  for (int k = 0; k < 5; ++k) peer_.Send(Standing(k));
  const lcmt_robot_state last_good = Standing(4);
  const auto max_age_ms = static_cast<int>(std::lround(kDampingRatesMaxAge_s * 1e3));
  for (int k = 5; k < 5 + max_age_ms + 10; ++k) {
    lcmt_robot_state bad = Standing(k);
    bad.q[7 + 11] =
        model_.joint(11).upper + StateLimits::kJointMargin_rad + 0.5;  // right ankle roll
    peer_.Send(bad);
    ASSERT_EQ(peer_.commands.size(), static_cast<std::size_t>(k + 1));
    const lcmt_joint_command& c = peer_.commands.back();
    EXPECT_EQ(c.mode, lcmt_joint_command::MODE_DAMPING);
    const bool fresh_enough = k - 4 <= max_age_ms;  // 1 ms of state time per seq
    for (int i = 0; i < kNumJoints; ++i) {
      const double lim = model_.joint(i).effort_limit;
      const double expected =
          fresh_enough ? std::clamp(-params_.safe_damping * last_good.v[6 + i], -lim, lim) : 0.0;
      EXPECT_EQ(c.tau[i], expected) << "seq " << k << " joint " << i;
    }
  }
  EXPECT_NE(peer_.commands[5 + max_age_ms - 1].tau[11], 0.0);
  EXPECT_EQ(service.counters().rejected_by[index(StateRejection::kInvalid)].load(),
            max_age_ms + 10);
  // An acceptable state is balanced again.
  peer_.Send(Standing(5 + max_age_ms + 10));
  EXPECT_EQ(peer_.commands.back().mode, lcmt_joint_command::MODE_BALANCE);
}

TEST_F(ControllerServiceInlineTest, CommandStreamHashIsTheHashOfTheCommandsSent) {
  ControllerService service(model_, params_, options_, &peer_.lcm);
  service.Start();
  for (int k = 0; k < 10; ++k) peer_.Send(Standing(k));
  lcmt_robot_state bad = Standing(10);
  bad.q[3] = 5.0;  // not a unit quaternion
  peer_.Send(bad);
  ASSERT_EQ(peer_.commands.size(), 11u);
  std::vector<std::size_t> all(peer_.commands.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  EXPECT_EQ(service.command_stream_hash(), StreamHash(peer_.commands, all));
}

TEST_F(ControllerServiceInlineTest, ARepeatOfTheStateAnsweredLastGetsTheSameBytesAndNoTick) {
  ControllerService service(model_, params_, options_, &peer_.lcm);
  std::vector<std::vector<std::uint8_t>> raw;  // every command's bytes, as sent
  struct RawSink {
    std::vector<std::vector<std::uint8_t>>* out;
    void On(const lcm::ReceiveBuffer* rbuf, const std::string&) {
      const auto* b = static_cast<const std::uint8_t*>(rbuf->data);
      out->emplace_back(b, b + rbuf->data_size);
    }
  } sink{&raw};
  peer_.lcm.subscribe(bus::kCommandChannel, &RawSink::On, &sink);
  service.Start();
  Reference ref(model_, params_);
  for (int k = 0; k < 5; ++k) {
    peer_.Send(Standing(k));
    Tick(&ref, Standing(k));
  }
  ASSERT_EQ(raw.size(), 5u);
  const std::size_t statuses = peer_.statuses.size();

  // The simulator's copy of state 4 (no answer reached it): the answer again,
  // byte for byte, with no tick (no status) and nothing refused.
  peer_.Send(Standing(4));
  ASSERT_EQ(raw.size(), 6u);
  EXPECT_EQ(raw[5], raw[4]);
  EXPECT_EQ(peer_.statuses.size(), statuses);
  const ControllerServiceCounters& n = service.counters();
  EXPECT_EQ(n.states_repeated.load(), 1);
  EXPECT_EQ(n.commands_repeated.load(), 1);
  EXPECT_EQ(n.commands_sent.load(), 5);
  EXPECT_EQ(n.states_rejected.load(), 0);

  // The next state is balanced as if the copy had never come: the tick on
  // states 0..5, and the hash that of the five commands and this one.
  peer_.Send(Standing(5));
  Tick(&ref, Standing(5));
  ASSERT_EQ(peer_.commands.size(), 7u);
  const lcmt_joint_command& c = peer_.commands.back();
  EXPECT_EQ(c.mode, lcmt_joint_command::MODE_BALANCE);
  for (int i = 0; i < kNumJoints; ++i) EXPECT_EQ(c.tau[i], ref.tau(i)) << i;
  EXPECT_EQ(service.command_stream_hash(), StreamHash(peer_.commands, {0, 1, 2, 3, 4, 6}));

  // Only that state repeats: seq 5 with another time stamp is out of order
  // (damped), and so is a copy of state 4 now.
  lcmt_robot_state odd = Standing(5);
  odd.utime += 1;
  peer_.Send(odd);
  peer_.Send(Standing(4));
  ASSERT_EQ(peer_.commands.size(), 9u);
  EXPECT_EQ(peer_.commands[7].mode, lcmt_joint_command::MODE_DAMPING);
  EXPECT_EQ(peer_.commands[8].mode, lcmt_joint_command::MODE_DAMPING);
  EXPECT_EQ(n.rejected_by[index(StateRejection::kOutOfOrder)].load(), 2);
  EXPECT_EQ(n.states_repeated.load(), 1);

  // A refused state is answered (damping) with its seq and time stamp; the
  // good state of that seq is another state, and is balanced.
  lcmt_robot_state bad = Standing(6);
  bad.q[9] = std::nan("");
  peer_.Send(bad);
  peer_.Send(Standing(6));
  ASSERT_EQ(peer_.commands.size(), 11u);
  EXPECT_EQ(peer_.commands[9].mode, lcmt_joint_command::MODE_DAMPING);
  EXPECT_EQ(peer_.commands[10].mode, lcmt_joint_command::MODE_BALANCE);
  EXPECT_EQ(peer_.commands[10].seq, 6);
  EXPECT_EQ(n.states_repeated.load(), 1);
}

/// What the sensors of a robot standing level and still in the posture of
/// Standing read: gravity's opposite on the accelerometer, no rate, the
/// encoders, and (loaded) 300 N on each ankle.
lcmt_sensors StandingSensors(std::int64_t seq, bool loaded) {
  const lcmt_robot_state st = Standing(seq);
  lcmt_sensors m{};
  m.seq = seq;
  m.utime = st.utime;
  m.run_id = kRunId;
  m.accelerometer[2] = 9.81;
  for (int j = 0; j < kNumJoints; ++j) {
    m.joint_position[j] = st.q[7 + j];
    m.joint_velocity[j] = 0.001 * static_cast<double>(j);
  }
  for (int f = 0; f < 2; ++f) m.ankle_wrench[f][5] = loaded ? 300.0 : 0.0;
  return m;
}

TEST_F(ControllerServiceInlineTest, EstimatedStateComesFromTheSensorsThroughTheEstimator) {
  options_.state_source = StateSource::kEstimated;
  options_.estimator = LoadEstimatorParams(DefaultEstimatorParamsPath());
  // These synthetic samples repeat bit for bit, as no real sensor's do.
  options_.estimator.frozen_samples = 0;
  ControllerService service(model_, params_, options_, &peer_.lcm);
  std::vector<lcmt_estimate> estimates;
  struct EstimateSink {
    std::vector<lcmt_estimate>* out;
    void On(const lcm::ReceiveBuffer*, const std::string&, const lcmt_estimate* m) {
      out->push_back(*m);
    }
  } sink{&estimates};
  peer_.lcm.subscribe(bus::kEstimateChannel, &EstimateSink::On, &sink);
  service.Start();
  peer_.Drain();

  // MBC_STATE is not read.
  peer_.Send(Standing(0));
  EXPECT_TRUE(peer_.commands.empty());
  EXPECT_EQ(service.counters().states_received.load(), 0);

  // Unloaded feet: no start, each sample answered (its own seq) by the
  // posture hold, PD to the first sample's joint angles: here
  // -kd theta_dot, with the ankles' own damping. No safe mode.
  for (int k = 0; k < 3; ++k) SendSensors(StandingSensors(k, false));
  ASSERT_EQ(peer_.commands.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const lcmt_joint_command& c = peer_.commands[static_cast<std::size_t>(k)];
    EXPECT_EQ(c.seq, k);
    EXPECT_EQ(c.mode, lcmt_joint_command::MODE_HOLD);
    for (int j = 0; j < kNumJoints; ++j) {
      const bool ankle = j % 6 >= 4;  // hip yaw, roll, pitch, knee, ankle pitch, roll
      const double kd = ankle ? params_.hold_ankle_kd : params_.hold_kd;
      EXPECT_DOUBLE_EQ(c.tau[j], -kd * 0.001 * j) << "k " << k << " joint " << j;
    }
  }
  EXPECT_EQ(service.counters().estimate_unusable.load(), 3);
  EXPECT_EQ(service.counters().safe_mode_entries.load(), 0);

  // Loaded: once the IMU has been quiet for initial.quiet_s the estimator
  // starts, and once its roll and pitch have settled the controller
  // balances on its estimate (held until then);
  // the same estimator fed the same samples and the tick on the state made
  // of its output and the encoders give the same torques.
  StateEstimator reference_estimator(model_, options_.estimator);
  EstimatorInput in;
  Reference ref(model_, params_);
  std::int64_t last_utime = -1;
  auto reference = [&](const lcmt_sensors& m) {
    in.dt_s = last_utime >= 0 ? static_cast<double>(m.utime - last_utime) * 1e-6 : 0.0;
    last_utime = m.utime;
    in.accel_I = Eigen::Vector3d(m.accelerometer[0], m.accelerometer[1], m.accelerometer[2]);
    in.gyro_I.setZero();
    for (int j = 0; j < kNumJoints; ++j) in.joint_position(j) = m.joint_position[j];
    for (int f = 0; f < 2; ++f) {
      for (int i = 0; i < 6; ++i)
        in.ankle_wrench[static_cast<std::size_t>(f)](i) = m.ankle_wrench[f][i];
    }
    return reference_estimator.Tick(in);
  };
  for (int k = 0; k < 3; ++k) reference(StandingSensors(k, false));
  int balanced = 0;
  const int start =
      3 + static_cast<int>(std::ceil(options_.estimator.start_quiet_s / 0.001 - 1e-6));
  for (int k = 3; k < start + 400; ++k) {
    const lcmt_sensors m = StandingSensors(k, true);
    SendSensors(m);
    const EstimatorOutput& out = reference(m);
    ASSERT_EQ(peer_.commands.size(), static_cast<std::size_t>(k + 1));
    const lcmt_joint_command& c = peer_.commands.back();
    EXPECT_EQ(c.seq, k);
    EXPECT_EQ(c.utime, m.utime);
    ASSERT_FALSE(estimates.empty());
    EXPECT_EQ(estimates.back().seq, k);
    EXPECT_EQ(estimates.back().healthy != 0, out.healthy);
    if (!out.healthy) {
      EXPECT_EQ(c.mode, lcmt_joint_command::MODE_HOLD) << k;
      continue;
    }
    ++balanced;
    EXPECT_EQ(c.mode, lcmt_joint_command::MODE_BALANCE);
    lcmt_robot_state s{};
    for (int i = 0; i < 7; ++i) s.q[i] = out.base_q(i);
    for (int i = 0; i < 6; ++i) s.v[i] = out.base_v(i);
    for (int j = 0; j < kNumJoints; ++j) {
      s.q[7 + j] = m.joint_position[j];
      s.v[6 + j] = m.joint_velocity[j];
    }
    s.foot_contact[0] = out.contact[0];
    s.foot_contact[1] = out.contact[1];
    Tick(&ref, s);
    for (int i = 0; i < kNumJoints; ++i) EXPECT_EQ(c.tau[i], ref.tau(i)) << "k " << k << " i " << i;
    for (int i = 0; i < 7; ++i) EXPECT_EQ(estimates.back().base_q[i], out.base_q(i));
  }
  // Standing level at the soles' mid-point: the base estimate is level, at rest.
  EXPECT_GE(balanced, 100);
  EXPECT_NEAR(estimates.back().base_q[3], 1.0, 1e-6);
  EXPECT_NEAR(estimates.back().base_v[0], 0.0, 1e-6);
  EXPECT_EQ(service.counters().safe_mode_entries.load(), 0);
  EXPECT_EQ(service.counters().states_rejected.load(), 0);
}

TEST_F(ControllerServiceInlineTest, AnImuOutLongerThanTheLimitEntersTheSafeModeAndIsCounted) {
  options_.state_source = StateSource::kEstimated;
  options_.estimator = LoadEstimatorParams(DefaultEstimatorParamsPath());
  options_.estimator.frozen_samples = 0;  // the samples repeat bit for bit
  ControllerService service(model_, params_, options_, &peer_.lcm);
  service.Start();
  peer_.Drain();
  constexpr int kNan = 500, kBack = 530, kEnd = 580;
  for (int k = 0; k < kNan; ++k) SendSensors(StandingSensors(k, true));
  ASSERT_EQ(peer_.commands.back().mode, lcmt_joint_command::MODE_BALANCE);
  const std::int64_t unusable = service.counters().estimate_unusable.load();
  ASSERT_EQ(service.counters().safe_mode_entries.load(), 0);
  // The gyro reads NaN for 30 samples, then again. Rejected samples keep
  // the previous estimate; from the 21st (over max_rejected_s, 20 ms) the
  // estimate is lost: damping, to the end, though the gyro is back.
  for (int k = kNan; k < kEnd; ++k) {
    lcmt_sensors m = StandingSensors(k, true);
    if (k < kBack) m.gyro[1] = std::numeric_limits<double>::quiet_NaN();
    SendSensors(m);
    ASSERT_EQ(peer_.commands.size(), static_cast<std::size_t>(k + 1));
    EXPECT_EQ(peer_.commands.back().mode,
              k < kNan + 20 ? lcmt_joint_command::MODE_BALANCE : lcmt_joint_command::MODE_DAMPING)
        << k;
  }
  EXPECT_EQ(service.counters().safe_mode_entries.load(), 1);
  EXPECT_EQ(service.counters().estimate_unusable.load() - unusable, kEnd - kNan - 20);
  const nlohmann::json j = nlohmann::json::parse(service.SummaryJson());
  EXPECT_EQ(j["estimator"]["sensor_faults"]["gyro"]["invalid"], kBack - kNan);
  EXPECT_EQ(j["estimator"]["sensor_faults"]["accelerometer"]["invalid"], 0);
  EXPECT_EQ(j["estimator"]["rejected_inputs"], kBack - kNan + 1);  // and the first sample's dt 0
  const auto names = j["estimator"]["faults_seen_names"].get<std::vector<std::string>>();
  EXPECT_NE(std::find(names.begin(), names.end(), "input_lost"), names.end());
}

TEST_F(ControllerServiceInlineTest, WallClockNeedsTheIoThread) {
  options_.clock = ControllerClock::kWall;
  EXPECT_THROW(ControllerService(model_, params_, options_, &peer_.lcm), std::invalid_argument);
}

}  // namespace
}  // namespace mbc
