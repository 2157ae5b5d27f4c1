#pragma once

#include <cstdint>

namespace mbc {

/// The `code` of mbc-controller's lcmt_text_status events on
/// MBC_CONTROLLER_EVENTS (source "mbc-controller"); the text is for people.
enum ControllerEventCode : std::int32_t {
  kEventStarted = 1,        ///< the control loop runs (sent once, at its start)
  kEventStateRejected = 2,  ///< the first rejections of each reason
  kEventSafeModeEnter = 3,  ///< no fresh state: the damping safe mode
  kEventSafeModeLeave =
      4,  ///< fresh state again; the integrated trajectory restarts from the measured one
  kEventTimeout = 5,          ///< no state past --timeout: the controller exits
  kEventResumedLockstep = 6,  ///< lockstep: the states resume (no reset)
  kEventTorqueSanitized = 7,  ///< reserved (not sent at present)
  /// --state estimated: the estimate started; the posture hold ends, balance begins
  kEventEstimateStarted = 8,
  /// --state estimated: no estimate yet; the posture hold answers (once, at its start)
  kEventPostureHold = 9,
};

}  // namespace mbc
