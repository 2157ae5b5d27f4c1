#pragma once

namespace mbc::bus {

inline constexpr const char* kStateChannel = "MBC_STATE";
inline constexpr const char* kCommandChannel = "MBC_COMMAND";
inline constexpr const char* kPushChannel = "MBC_PUSH";
inline constexpr const char* kControllerStatusChannel = "MBC_CONTROLLER_STATUS";
inline constexpr const char* kSimTruthChannel = "MBC_SIM_TRUTH";
inline constexpr const char* kSimStatusChannel = "MBC_SIM_STATUS";
inline constexpr const char* kControllerEventsChannel = "MBC_CONTROLLER_EVENTS";

}  // namespace mbc::bus
