#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "mbc/monitor/channel_stats.h"

namespace mbc::monitor {

struct MonitorOptions {
  std::string url;         ///< shown in the title line
  double window_s = 1.0;   ///< statistics window [s]
  double refresh_hz = 10;  ///< screen refresh and sparkline sampling rate [Hz]
};

/// The terminal view (ncurses): the channel table, a channel's decoded
/// fields, live sparklines of picked numeric fields, help on '?'. Listens on
/// every channel of lcm. Returns 0 when the user quits ('q') or *interrupt
/// becomes true; 2 when stdin or stdout is not a terminal.
int RunMonitorUi(lcm::LCM* lcm, const MonitorOptions& options, const std::atomic<bool>* interrupt);

/// Listens on every channel for duration_s and returns the channel table at
/// the end (for `mbc monitor --once --json`). listening, if set, is called
/// once the subscription is in place (LCM's set-up of the receive socket,
/// during which it discards other messages, is over): from then on every
/// message is counted.
std::vector<ChannelSnapshot> ListenOnce(lcm::LCM* lcm, double duration_s, double window_s,
                                        const std::atomic<bool>* interrupt,
                                        const std::function<void()>& listening = {});

}  // namespace mbc::monitor
