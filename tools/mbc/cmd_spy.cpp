// mbc spy: lcm-spy (Java, graphical) with the mbc types inside a bus.
#include <cstdio>
#include <memory>

#include "cmd_common.h"
#include "mbc/bus/lcm_url.h"
#include "mbc/process/spawn.h"
#include "mbc/spy/spy.h"

namespace mbc::cli {

Command AddSpyCommand(CLI::App* parent) {
  struct Options {
    BusOptions bus;
    bool print_only = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* app = parent->add_subcommand(
      "spy", "Start lcm-spy (graphical, Java) with the mbc message types inside a bus");
  AddBusOptions(app, &o->bus);
  app->add_flag("--print-command", o->print_only, "Print the java command line and exit");
  return {app, [o]() {
            if (o->print_only) {
              const std::string url =
                  o->bus.lcm_url.empty() ? bus::DefaultLcmUrl() : o->bus.lcm_url;
              std::string line;
              for (const std::string& a : spy::SpyCommandLine(url))
                line += (line.empty() ? "" : " ") + a;
              std::printf("%s\n", line.c_str());
              return 0;
            }
            if (!spy::HaveDisplay()) {
              std::fprintf(
                  stderr,
                  "mbc spy: no display (neither DISPLAY nor WAYLAND_DISPLAY is set); lcm-spy is "
                  "a graphical program. In a terminal use `mbc monitor --bus NAME`; over ssh "
                  "use X forwarding (ssh -X).\n");
              return kUsageError;
            }
            const std::string url = AttachBus(o->bus, "mbc spy");
            // A child in the same process group: Ctrl-C ends both.
            try {
              const int rc = process::Run(spy::SpyCommandLine(url));
              return rc < 0 ? 1 : rc;
            } catch (const process::SpawnError& e) {
              std::fprintf(stderr, "mbc spy: %s\n", e.what());
              return 1;
            }
          }};
}

}  // namespace mbc::cli
