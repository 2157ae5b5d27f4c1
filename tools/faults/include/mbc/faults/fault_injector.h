#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "mbc/faults/fault_relay.h"
#include "mbc/faults/fault_spec.h"
#include "mbc/faults/sensor_faults.h"

namespace mbc::faults {

/// The `code` of the injector's events on MBC_FAULTS_EVENTS (source "mbc faults").
enum FaultsEventCode : std::int32_t {
  kFaultsEventStarted = 1,  ///< relaying (sent once, at the start; text "started: SPEC")
  kFaultsEventStopped = 2,  ///< the end, with the counters ("stopped: ...")
};

struct InjectorOptions {
  std::string lcm_url;
  FaultSpec spec;
  /// Per link: the channel the sender publishes on and the one the receiver
  /// listens to (mbc run starts the receivers with --state-channel and
  /// --command-channel).
  std::array<std::string, kNumLinks> in_channel;
  std::array<std::string, kNumLinks> out_channel;
  /// With sensor faults in the spec: the samples are relayed from the first
  /// to the second, changed as the spec says and at once (no link faults).
  std::string sensors_in_channel, sensors_out_channel;
  double duration_s = 0;     ///< stop after this long; 0 = until stopped [s]
  std::string summary_path;  ///< counters as JSON at exit; empty = none
  bool quiet = false;
};

/// Default channels: MBC_STATE -> MBC_STATE_FAULTED, MBC_COMMAND ->
/// MBC_COMMAND_FAULTED, MBC_SENSORS -> MBC_SENSORS_FAULTED.
InjectorOptions DefaultInjectorOptions();

/// The counters of a relay as JSON: {"spec", "seed", "state": {...},
/// "command": {...}}, and with a sensor faulter "sensors": {"received",
/// "changed", "passed_unsealed", SENSOR: {"frozen", "saturated", "nan"}...}.
nlohmann::json CountersJson(const FaultRelay& relay, const SensorFaulter* sensors = nullptr);

/// Relays the two links through a FaultRelay on one thread (poll on the LCM
/// socket, deliveries at their due time on CLOCK_MONOTONIC) until *stop or
/// the duration. Announces itself on MBC_FAULTS_EVENTS (kFaultsEventStarted, "started: SPEC") and
/// at the end prints the counters on stderr. Returns 0, or 2 when LCM cannot
/// be opened.
int RunFaultInjector(const InjectorOptions& options, const std::atomic<bool>* stop);

}  // namespace mbc::faults
