#pragma once
// mbc-sim's service around the Simbody core: publishes MBC_STATE,
// MBC_SIM_TRUTH and MBC_SENSORS every control period, applies MBC_COMMAND,
// takes pushes from MBC_PUSH, reports on MBC_SIM_STATUS and sums the run up
// (docs/simulator.md).

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include "mbc/bus/duration_histogram.h"
#include "mbc/lcmt_robot_state.hpp"
#include "mbc/lcmt_sensors.hpp"
#include "mbc/lcmt_sim_truth.hpp"
#include "mbc/sim_service/command_mailbox.h"
#include "mbc/simulator/scenario.h"
#include "mbc/simulator/sensors.h"
#include "mbc/simulator/simulator.h"

namespace mbc {
namespace sim {

struct SimServiceOptions {
  std::int64_t run_id = 1;       ///< stamped on every message; commands of other runs refused
  bool lockstep = true;          ///< false: realtime, against the wall clock
  double duration_s = 10.0;      ///< the run ends at this simulated time [s]
  double command_timeout_s = 5;  ///< stop when the controller is silent this long [s]
  double hold_time_s = 0.02;     ///< realtime: longest a command is held, by its state's age [s]
  /// >= 0: the run ends this long after a link other than the soles first
  /// touched (exit_reason "fell"); < 0: it runs to its duration [s].
  double stop_after_fall_s = -1;
  /// Where the commands come from (MBC_COMMAND_FAULTED behind `mbc faults`).
  std::string command_channel = "MBC_COMMAND";
  /// When > 0 and Run()'s caller runs SCHED_FIFO: the caller's priority for
  /// the loop, taken once the receive thread has started at the caller's own
  /// (mbc-sim --realtime: bus::kSimLoopPriority, below the receive threads
  /// and the controller's), given back when the loop ends.
  int loop_priority = 0;
};

/// One lockstep exchange's outcome (TakeCommandAndStep).
enum class LockstepStep {
  kStepped,  ///< the command answering the state was applied and one period integrated
  kWaiting,  ///< no command answering the state yet
  kFailed,   ///< the integration failed (exit_reason integration_failed)
};

/// The simulator as an LCM service. Run() is the process: an LCM receive
/// thread hands commands and pushes to a CommandMailbox, and the caller's
/// thread runs the lockstep or realtime loop. The lockstep run is also
/// callable without threads: Start(), RunLockstep with a wait that handles
/// the LCM (e.g. a memq:// LCM whose other subscriber is the controller),
/// Stop(); or the exchange itself: PublishLockstepState(k), then (after the
/// LCM has delivered the answer) TakeCommandAndStep(k).
class SimService {
 public:
  /// Subscribes the command channel and MBC_PUSH on *lcm; both *sim and *lcm
  /// must outlive the service. The scenario's own pushes are already
  /// scheduled on *sim.
  SimService(const Scenario& scenario, const SimServiceOptions& options, Simulator* sim,
             lcm::LCM* lcm);
  ~SimService();
  SimService(const SimService&) = delete;
  SimService& operator=(const SimService&) = delete;

  /// Runs the loop of options.lockstep until the duration, *stop, a command
  /// timeout or a failed integration, on the calling thread at
  /// options.loop_priority (the receive thread keeps the caller's). Returns 0
  /// (completed or stopped), 3 (the controller was silent past the command
  /// timeout) or 4 (the integration failed).
  int Run(const std::atomic<bool>* stop);

  /// Says on MBC_SIM_STATUS that the run starts, and starts its wall clock.
  void Start();
  /// The lockstep loop: for k = 0, 1, ... PublishLockstepState(k), then
  /// TakeCommandAndStep(k) until it steps, calling wait(ns) between tries to
  /// let an answer arrive (ns: the longest it may wait) until the command
  /// timeout. Ends and returns as Run does (0, 3 or 4); Start() first.
  int RunLockstep(const std::atomic<bool>* stop,
                  const std::function<void(std::int64_t wait_ns)>& wait);
  /// Stops the run's wall clock (exit reason "signal" when interrupted) and
  /// reports the commands and pushes refused so far.
  void Stop(bool interrupted);

  /// Publishes state k, its truth and its sensor readings (seq k, utime of the simulated time)
  /// and schedules the pushes received since the last period. Returns false
  /// when the duration is reached, or stop_after_fall_s after a fall: state
  /// k is then the last and needs no answer.
  bool PublishLockstepState(std::int64_t k);
  /// Takes the newest command if the mailbox has a new one; when it answers
  /// state k, applies it and integrates one period. Never waits.
  LockstepStep TakeCommandAndStep(std::int64_t k);

  /// The summary of the run as one JSON object (docs/simulator.md, End).
  std::string SummaryJson() const;
  /// Says the run's end in one line on stderr and MBC_SIM_STATUS.
  void Finish();

  const std::string& exit_reason() const { return exit_reason_; }
  const CommandMailbox& mailbox() const { return mailbox_; }

 private:
  void HandleCommand(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void HandlePush(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  int RunRealtime(const std::atomic<bool>* stop);
  void Status(std::int8_t level, std::int32_t code, const std::string& text);
  std::int64_t Utime() const;
  void Publish(std::int64_t seq);
  void PublishSensors(std::int64_t seq);
  /// Lockstep: publishes the last state and sensor sample again, the same
  /// bytes (an unanswered state: it or its answer may have been lost).
  void Resend();
  void HandlePushes();
  /// Says on MBC_SIM_STATUS why commands and pushes were refused in the
  /// handler (the first of each kind and every 1000th).
  void ReportRejections();
  bool Apply(const CommandMail& c);
  void SetZeroTorque();
  bool Step();
  /// stop_after_fall_s has passed since the first contact of a link other
  /// than the soles: says so (exit_reason "fell").
  bool FallenLongEnough();
  /// Commands refused: by the mailbox (other runs' apart) and by the simulator.
  std::int64_t commands_rejected(const MailboxRejections& r) const;

  const Scenario& scenario_;
  const SimServiceOptions options_;
  Simulator& sim_;
  lcm::LCM& lcm_;
  CommandMailbox mailbox_;
  lcm::Subscription* command_subscription_ = nullptr;
  lcm::Subscription* push_subscription_ = nullptr;

  RobotState state_;
  SimTruth truth_;
  lcmt_robot_state state_msg_;
  lcmt_sim_truth truth_msg_;
  std::uint8_t state_buffer_[1024] = {};
  int state_bytes_ = 0;  ///< of the last state in state_buffer_
  /// The noise of the simulator's sensors (SimConfig::sensors), one sample per state.
  SensorModel sensor_model_;
  SensorReadings ideal_sensors_;
  SensorReadings sensors_;
  lcmt_sensors sensors_msg_;
  std::uint8_t sensors_buffer_[512] = {};
  int sensors_bytes_ = 0;  ///< of the last sample in sensors_buffer_
  /// Lockstep: states published again because no answer came (Resend).
  std::int64_t states_resent_ = 0;
  std::int64_t version_ = 0;  ///< the mailbox version of the newest command looked at
  MailboxRejections reported_;

  std::string exit_reason_ = "completed";
  std::int64_t start_ns_ = 0;  ///< the wall clock at Start()
  double wall_time_s_ = 0.0;
  double min_trunk_ratio_ = 1e9;
  bool other_contact_seen_ = false;
  double other_contact_time_s_ = 0.0;
  std::string other_contact_link_;
  std::int64_t commands_not_applied_ = 0;  ///< taken but refused by Simulator::SetJointTorques
  std::int64_t commands_late_ = 0;
  /// Applied in the period of the state they answer (realtime: arrived
  /// before that period was integrated; lockstep: every one).
  std::int64_t commands_on_time_ = 0;
  std::int64_t hold_expired_steps_ = 0;
  double max_command_age_s_ = 0.0;  ///< realtime: oldest command applied, by the age of its state
  std::int64_t overruns_ = 0;
  /// When each of the last kPublishedRing states was published (by seq),
  /// for the latency of the command that answers it.
  static constexpr int kPublishedRing = 64;
  std::array<std::int64_t, kPublishedRing> published_seq_{};
  std::array<std::int64_t, kPublishedRing> published_ns_{};
  /// State published to its answer taken by the receive thread, for every
  /// command applied (wall clock, both loops) [us].
  bus::DurationHistogram command_latency_;
  /// The integration of one control period (Simulator::Step), wall clock [us].
  bus::DurationHistogram step_us_;
  std::int64_t pushes_accepted_ = 0;
  std::int64_t pushes_rejected_ = 0;
};

}  // namespace sim
}  // namespace mbc
