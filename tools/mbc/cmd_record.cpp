// mbc record: lcm-logger on a bus, then the sequence check of the log.
#include <memory>

#include "cmd_common.h"
#include "mbc/record/log_gaps.h"
#include "mbc/record/recorder.h"

namespace mbc::cli {

Command AddRecordCommand(CLI::App* parent) {
  struct Options {
    BusOptions bus;
    record::RecordOptions record;
    bool check_only = false;
    int parent_pid = 0;
  };
  auto opt = std::make_shared<Options>();
  opt->record.out_path = "mbc.lcm";
  CLI::App* app = parent->add_subcommand(
      "record",
      "Record a bus to an LCM log with lcm-logger (large receive buffer), then report sequence "
      "gaps of MBC_STATE, MBC_COMMAND and the other channels with a seq field");
  app->add_option("log", opt->record.out_path, "LCM log to write (or to check with --check)")
      ->capture_default_str();
  app->add_option("--duration", opt->record.duration_s, "Seconds to record; 0 = until Ctrl-C")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app->add_flag("--check", opt->check_only, "Only check an existing log's sequence numbers");
  app->add_flag("--quiet", opt->record.quiet, "No progress line");
  app->add_flag("--builtin", opt->record.builtin,
                "Record in this process with an unbounded LCM queue instead of lcm-logger (whose "
                "30-message queue drops the backlog after a stall)");
  AddBusOptions(app, &opt->bus);
  AddStopWithOption(app, &opt->parent_pid);
  return {app, [opt]() {
            if (opt->check_only) {
              const record::LogGapReport r = record::CheckLogGaps(opt->record.out_path);
              std::printf("%s: %lld events\n%s", opt->record.out_path.c_str(),
                          static_cast<long long>(r.events), record::FormatGapReport(r).c_str());
              return r.complete() ? 0 : 1;
            }
            opt->record.lcm_url = AttachBus(opt->bus, "mbc record");
            CatchInterrupts();
            StopWithParent(opt->parent_pid);
            return record::RecordBus(opt->record, InterruptFlag());
          }};
}

}  // namespace mbc::cli
