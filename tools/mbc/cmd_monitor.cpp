// mbc monitor: a live table of the channels of a bus in the terminal, or one
// JSON snapshot for scripts.
#include <cstdio>
#include <memory>

#include <lcm/lcm-cpp.hpp>

#include "cmd_common.h"
#include "mbc/monitor/monitor_ui.h"

namespace mbc::cli {

Command AddMonitorCommand(CLI::App* parent) {
  struct Options {
    BusOptions bus;
    bool once = false;
    bool json = false;
    double duration_s = 2.0;
    double window_s = 1.0;
    double refresh_hz = 10;
  };
  auto o = std::make_shared<Options>();
  CLI::App* app = parent->add_subcommand(
      "monitor",
      "Live table of the bus's channels in the terminal: type (by fingerprint), rate, jitter, "
      "bandwidth, age, decode errors; a channel's decoded fields and sparklines ('?' for keys)");
  AddBusOptions(app, &o->bus);
  app->add_flag("--once", o->once, "Listen for --duration seconds, print the table once and exit");
  app->add_flag("--json", o->json, "With --once: the table as JSON");
  app->add_option("--duration", o->duration_s, "Listening time of --once [s]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app->add_option("--window", o->window_s, "Statistics window [s]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app->add_option("--refresh", o->refresh_hz, "Screen refresh rate [Hz]")
      ->check(CLI::Range(1.0, 60.0))
      ->capture_default_str();
  return {app, [o]() {
            if (o->json && !o->once) throw UsageError("mbc monitor: --json needs --once");
            const std::string url = AttachBus(o->bus, "mbc monitor");
            lcm::LCM lcm(url);
            if (!lcm.good()) throw UsageError("mbc monitor: cannot open LCM at " + url);
            CatchInterrupts();
            if (!o->once) {
              monitor::MonitorOptions mo;
              mo.url = url;
              mo.window_s = o->window_s;
              mo.refresh_hz = o->refresh_hz;
              return monitor::RunMonitorUi(&lcm, mo, InterruptFlag());
            }
            // On stderr, so that stdout stays the table (or the JSON) alone.
            const std::vector<monitor::ChannelSnapshot> snap =
                monitor::ListenOnce(&lcm, o->duration_s, o->window_s, InterruptFlag(), [&] {
                  std::fprintf(stderr, "mbc monitor: listening on %s for %g s\n", url.c_str(),
                               o->duration_s);
                  std::fflush(stderr);
                });
            if (o->json) {
              nlohmann::json j = monitor::SnapshotJson(snap);
              j["lcm_url"] = url;
              j["duration_s"] = o->duration_s;
              j["window_s"] = o->window_s;
              std::printf("%s\n", j.dump(2).c_str());
            } else {
              std::printf("%-24s %-28s %10s %10s %10s %9s %10s %8s\n", "CHANNEL", "TYPE", "RATE Hz",
                          "JITTER ms", "kB/s", "AGE s", "MSGS", "ERRORS");
              for (const monitor::ChannelSnapshot& s : snap) {
                std::printf("%-24s %-28s %10.1f %10.3f %10.2f %9.3f %10lld %8lld\n",
                            s.channel.c_str(), s.type.c_str(), s.rate_hz, s.jitter_ms,
                            s.bandwidth_Bps / 1000.0, s.age_s, static_cast<long long>(s.count),
                            static_cast<long long>(s.decode_errors));
              }
            }
            return 0;
          }};
}

}  // namespace mbc::cli
