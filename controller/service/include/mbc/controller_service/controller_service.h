#pragma once

#include <semaphore.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "mbc/bus/duration_histogram.h"
#include "mbc/bus/latest.h"
#include "mbc/controller/balance_controller.h"
#include "mbc/controller_service/state_check.h"
#include "mbc/estimator/estimator.h"
#include "mbc/estimator/estimator_params.h"
#include "mbc/lcmt_controller_status.hpp"
#include "mbc/lcmt_estimate.hpp"
#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_robot_state.hpp"
#include "mbc/lcmt_sensors.hpp"

namespace mbc {

enum class ControllerClock { kSim, kWall };

/// The safe mode's joint damping uses the last accepted state's rates while
/// they are at most this old (by the states' time stamps in lockstep, by the
/// wall clock without states), zero torque after: a wall-clock safe mode
/// begins one stale period (20 ms) after the last state and damps for 30 ms [s].
constexpr double kDampingRatesMaxAge_s = 0.05;

/// Where the base state and the contacts the controller uses come from.
/// kTrue: MBC_STATE, the simulator's exact state. kEstimated: MBC_SENSORS
/// through the state estimator (docs/estimation.md); nothing else from the
/// simulator reaches the controller, MBC_STATE is not subscribed.
enum class StateSource { kTrue, kEstimated };
/// "true" / "estimated", and back (false for any other name).
const char* ToString(StateSource source);
bool ParseStateSource(const std::string& name, StateSource* source);

struct ControllerServiceOptions {
  ControllerClock clock = ControllerClock::kSim;
  /// Wall clock: a state is answered as it arrives; without one the loop
  /// ticks at this rate (stale guard, safe mode, timeout) [Hz].
  double rate_hz = 1000;
  std::array<double, kNumFeet> friction{0.8, 0.8};
  bool zero_torque = false;     ///< answer every state with zero torque
  std::int64_t run_id = 0;      ///< accept only this run id; 0 = the first one seen
  double state_timeout_s = 10;  ///< exit when no state arrives for this long [s]
  double duration_s = 0;        ///< stop after this long; 0 = until stopped [s]
  bool realtime = false;        ///< ask for SCHED_FIFO and mlockall
  int cpu = -1;                 ///< pin the control thread to this CPU; -1 = no
  bool quiet = false;           ///< no progress lines on stderr
  /// Where the states come from (MBC_STATE_FAULTED behind `mbc faults`).
  std::string state_channel = "MBC_STATE";
  /// Where the sensor samples come from with kEstimated (MBC_SENSORS_FAULTED
  /// behind `mbc faults` with sensor faults).
  std::string sensors_channel = "MBC_SENSORS";
  /// Wall clock: no fresh state for longer than the stale period enters the
  /// damping safe mode, and leaving it restarts Eq. (17)'s integrator from
  /// the measured state. Off (tests only): every tick runs the balance
  /// controller on the newest state however old, as a naive fixed-rate loop would.
  bool stale_guard = true;
  /// false: no I/O thread and no Run(); whoever calls the LCM's handle()
  /// (one process holding the simulator too, on memq://) has each sim-clock
  /// state answered inside the handler, as RunSimClock would answer it.
  bool io_thread = true;
  StateSource state_source = StateSource::kTrue;
  /// kEstimated: the estimator's parameters (config/estimator.yaml).
  EstimatorParams estimator;
  /// kEstimated: the known motion of the ground under each foot, as the
  /// friction is known (mbc-controller --support-motion); default still.
  SupportMotion support_motion;
};

/// What the service counted; readable from any thread.
struct ControllerServiceCounters {
  std::atomic<std::int64_t> states_received{0};
  std::atomic<std::int64_t> states_rejected{0};  ///< every rejected state, the sum of rejected_by
  std::array<std::atomic<std::int64_t>, kNumStateRejections> rejected_by{};  ///< by StateRejection
  std::atomic<std::int64_t> decode_errors{0};  ///< = rejected_by[kUndecodable]
  std::atomic<std::int64_t> commands_sent{0};
  /// Sim clock: states that were the state answered last, published again
  /// by a simulator that had no answer yet; each is answered with the same
  /// command bytes again (commands_repeated), not ticked nor counted in
  /// commands_sent.
  std::atomic<std::int64_t> states_repeated{0};
  std::atomic<std::int64_t> commands_repeated{0};
  std::atomic<std::int64_t> deadline_misses{0};
  std::atomic<std::int64_t> safe_mode_entries{0};
  /// Torques made finite or clamped to the URDF limit just before sending
  /// (the balance tick clamps already: this is the last line).
  std::atomic<std::int64_t> torques_sanitized{0};
  std::atomic<bool> in_safe_mode{false};
  // kEstimated only.
  std::atomic<std::int64_t> sensors_received{0};
  /// Sensor samples answered with damping because the estimate was not
  /// usable (not started, no contact for too long, covariance invalid).
  std::atomic<std::int64_t> estimate_unusable{0};
  std::atomic<std::int64_t> estimator_rejected_inputs{0};  ///< the estimator's own counter
  std::atomic<std::int64_t> estimator_gated_updates{0};    ///< the estimator's own counter
  /// The estimator's refused readings per sensor (index(Sensor)): invalid,
  /// saturated, frozen (SensorFaultCounts).
  std::array<std::array<std::atomic<std::int64_t>, 3>, kNumSensors> estimator_sensor_faults{};
  /// EstimatorFault bits seen at least once during the run.
  std::atomic<std::uint32_t> estimator_faults_seen{0};
};

/// mbc-controller: subscribes MBC_STATE, runs the balance tick, publishes
/// MBC_COMMAND and MBC_CONTROLLER_STATUS (and events on MBC_CONTROLLER_EVENTS).
/// An I/O thread runs LCM and only decodes and hands states over (lock-free);
/// the control thread (the caller of Run) does all the math. Without the I/O
/// thread (options.io_thread false, sim clock only) the caller of the LCM's
/// handle() does it: Start(), then each state is answered as it is handled.
class ControllerService {
 public:
  ControllerService(const RobotModel& model, const BalanceParams& params,
                    const ControllerServiceOptions& options, lcm::LCM* lcm);
  ~ControllerService();
  ControllerService(const ControllerService&) = delete;
  ControllerService& operator=(const ControllerService&) = delete;

  /// Runs until *stop becomes true, the duration ends or the state stream
  /// times out. Returns 0 on a normal stop, 3 on a state timeout.
  int Run(const std::atomic<bool>* stop);
  /// Says on MBC_CONTROLLER_EVENTS that the controller started (Run's first
  /// event); without the I/O thread, call it before the first state.
  void Start();

  const ControllerServiceCounters& counters() const { return counters_; }
  const bus::DurationHistogram& tick_stats() const { return stats_; }
  /// One line with the counters and tick times, for the end of a run.
  std::string SummaryLine() const;
  /// The same as JSON text, with the FNV-1a hash of every command sent (seq
  /// and torques, in order), so that two runs can be compared bit for bit.
  std::string SummaryJson() const;
  std::uint64_t command_stream_hash() const { return command_hash_; }

 private:
  struct StampedState {
    lcmt_robot_state msg;
    std::int64_t received_ns;
    lcmt_sensors sensors;  ///< kEstimated: the sample (msg is then unused)
  };

  void IoLoop();
  void HandleState(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void HandleSensors(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  /// The admission both handlers apply: decodes rbuf exactly into *msg
  /// (counting it in *received), checks its seal and run id; false, counted
  /// as a rejection, for any that fails.
  template <class Msg>
  bool Admit(const lcm::ReceiveBuffer* rbuf, Msg* msg, std::atomic<std::int64_t>* received);
  /// Stamps scratch_ and answers it (sim clock) or hands it to the control thread.
  void HandOver();
  /// kEstimated: ticks the estimator on st.sensors and writes the state the
  /// controller sees into estimated_state_ (seq, utime and run id of the
  /// sample, base from the estimate, joints from the encoders) and publishes
  /// MBC_ESTIMATE. False when the estimate is not usable.
  bool Estimate(const lcmt_sensors& m);
  /// The state to control on: st.msg, or (kEstimated) the estimate of
  /// st.sensors; nullptr when that is not usable.
  const lcmt_robot_state* StateOf(const StampedState& st);
  int RunSimClock(const std::atomic<bool>* stop);
  /// The sim clock's answer to one state: accepted, it is controlled (and a
  /// safe mode left, the control state kept); rejected, it is answered with
  /// damping when it is of this run. Allocation-free but for the events.
  /// Sim clock: answers st, or, when it is the state answered last again
  /// (KeyOf), publishes that answer's bytes again.
  void AnswerState(const StampedState& st);
  /// AnswerState for a state not answered yet.
  void AnswerFresh(const StampedState& st);
  /// What makes a state the same state again: run, seq, time stamp, crc32.
  struct StateKey {
    std::int64_t run_id = 0;
    std::int64_t seq = -1;
    std::int64_t utime = 0;
    std::int32_t crc32 = 0;
    bool operator==(const StateKey& o) const {
      return run_id == o.run_id && seq == o.seq && utime == o.utime && crc32 == o.crc32;
    }
  };
  StateKey KeyOf(const StampedState& st) const;
  int RunWallClock(const std::atomic<bool>* stop);
  /// Waits for the I/O thread's post of a new state until until_ns
  /// (MonotonicNs); true when one was posted.
  bool WaitForState(std::int64_t until_ns);
  /// Validates a state; on success fills input_ and returns true.
  bool Accept(const lcmt_robot_state& s);
  void Reject(StateRejection why);
  /// Says on MBC_CONTROLLER_EVENTS when a kind of rejection first happens
  /// and at every 1000th (the I/O thread only counts).
  void ReportRejections();
  /// Runs the tick on input_ and publishes the command and the status.
  void Control(const lcmt_robot_state& s, std::int64_t tick_start_ns);
  /// Joint damping on the last accepted state's rates, answering s; zero
  /// torque once those rates are more than kDampingRatesMaxAge_s old
  /// (rates_age_s), since a damping torque on rates that no longer change is
  /// a constant torque, which spins a joint with nothing against it (a
  /// swing foot's ankle) without bound.
  void SendDamping(const lcmt_robot_state& s, double rates_age_s);
  /// The age of the last accepted state's rates when s arrives, by their time stamps [s].
  double RatesAge(const lcmt_robot_state& s) const;
  /// kEstimated, before the estimate starts: joint PD to the posture of the
  /// first sample (safety.hold_*), on sample m's encoders, answering s.
  void SendHold(const lcmt_robot_state& s, const lcmt_sensors& m);
  void PublishCommand(const lcmt_robot_state& s, std::int8_t mode);
  void PublishStatus(const lcmt_robot_state& s, double tick_us);
  void Event(std::int8_t level, std::int32_t code, const char* text);

  const RobotModel& model_;
  const BalanceParams params_;
  const ControllerServiceOptions options_;
  lcm::LCM* lcm_;

  std::thread io_thread_;
  std::atomic<bool> io_stop_{false};
  bus::LatestValue<StampedState> latest_;
  sem_t state_ready_;
  StampedState scratch_{};

  BalanceWorkspace ws_;
  BalanceInput input_;
  JointVector tau_ = JointVector::Zero();
  lcmt_joint_command command_{};
  lcmt_controller_status status_{};
  std::vector<std::uint8_t> buffer_;
  /// The last command as published (PublishCommand), command_bytes_ long.
  std::vector<std::uint8_t> command_buffer_;
  int command_bytes_ = 0;
  std::int64_t commands_published_ = 0;  ///< PublishCommand calls
  StateKey answered_;                    ///< the state the last command answered
  StateAcceptor acceptor_;
  std::array<std::int64_t, kNumStateRejections> rejections_reported_{};
  const char* last_rejection_reason_[kNumStateRejections] = {};
  std::unique_ptr<StateEstimator> estimator_;  ///< kEstimated only
  EstimatorInput estimator_input_;
  lcmt_robot_state estimated_state_{};
  lcmt_estimate estimate_msg_{};
  std::int64_t last_sensor_utime_ = -1;
  bool holding_ = false;  ///< kEstimated: the estimate has not started; SendHold answers
  bool hold_posture_set_ = false;
  JointVector hold_posture_ = JointVector::Zero();  ///< the first sample's joint angles
  bool have_state_ = false;
  lcmt_robot_state last_state_{};
  std::int64_t last_state_ns_ = 0;
  std::int64_t last_arrival_ns_ = 0;   ///< sim clock: when the last state of this run arrived
  std::int32_t last_fault_flags_ = 0;  ///< the service's FAULT_* bits since the last status
  std::uint64_t command_hash_ = 14695981039346656037ull;  // FNV-1a offset basis
  ControllerServiceCounters counters_;
  bus::DurationHistogram stats_;
};

/// What mbc-controller's --mode and --strategy do: mode balance, net_wrench,
/// joint_pd (BalanceParams::method) or zero_torque (options->zero_torque);
/// strategy empty (the parameter file's), linear_priority, angular_priority or
/// a number in [0, 1]. Returns false, with *error saying why, on an unknown
/// mode or a strategy it cannot read.
bool ApplyModeAndStrategy(const std::string& mode, const std::string& strategy,
                          BalanceParams* params, ControllerServiceOptions* options,
                          std::string* error);

}  // namespace mbc
