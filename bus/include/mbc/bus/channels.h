#pragma once

namespace mbc::bus {

inline constexpr const char* kStateChannel = "MBC_STATE";
inline constexpr const char* kCommandChannel = "MBC_COMMAND";
inline constexpr const char* kPushChannel = "MBC_PUSH";
inline constexpr const char* kControllerStatusChannel = "MBC_CONTROLLER_STATUS";
inline constexpr const char* kSimTruthChannel = "MBC_SIM_TRUTH";
/// What the simulated sensors read (lcmt_sensors), with every state.
inline constexpr const char* kSensorsChannel = "MBC_SENSORS";
/// The state estimate mbc-controller controls on with --state estimated (lcmt_estimate).
inline constexpr const char* kEstimateChannel = "MBC_ESTIMATE";
inline constexpr const char* kSimStatusChannel = "MBC_SIM_STATUS";
inline constexpr const char* kControllerEventsChannel = "MBC_CONTROLLER_EVENTS";
/// What the fault injector (`mbc faults`, `mbc run --faults`) hands on: the
/// controller then listens to the first, the simulator to the second.
inline constexpr const char* kFaultedStateChannel = "MBC_STATE_FAULTED";
inline constexpr const char* kFaultedCommandChannel = "MBC_COMMAND_FAULTED";
/// The sensor samples after the injector's sensor faults (only with sensor
/// faults in the spec; the controller then reads them with --state estimated).
inline constexpr const char* kFaultedSensorsChannel = "MBC_SENSORS_FAULTED";
inline constexpr const char* kFaultsEventsChannel = "MBC_FAULTS_EVENTS";
/// LCM's own: its UDP multicast provider sends one message here (not an
/// LCM type) when a process starts receiving, to test the loopback.
inline constexpr const char* kLcmSelfTestChannel = "LCM_SELF_TEST";

}  // namespace mbc::bus
