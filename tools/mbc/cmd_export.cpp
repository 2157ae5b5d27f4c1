// mbc export: one CSV per channel of an LCM log.
#include <cstdio>
#include <memory>

#include "cmd_common.h"
#include "mbc/export/csv_export.h"

namespace mbc::cli {

Command AddExportCommand(CLI::App* parent) {
  struct Options {
    std::string log;
    std::string csv_dir;
    std::string channels;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* app = parent->add_subcommand(
      "export", "Write one CSV per channel of an LCM log (log_time_s, then the flattened fields)");
  app->add_option("log", opt->log, "LCM log")->required()->check(CLI::ExistingFile);
  app->add_option("--csv", opt->csv_dir, "Output directory (one CHANNEL.csv each)")->required();
  app->add_option("--channels", opt->channels, "Only channels matching this regex (whole name)");
  return {app, [opt]() {
            const exporter::CsvExportResult r =
                exporter::ExportCsv(opt->log, opt->csv_dir, opt->channels);
            for (const auto& [name, c] : r.channels) {
              std::printf(
                  "%-22s %-30s %8lld rows -> %s%s\n", name.c_str(), c.type.c_str(),
                  static_cast<long long>(c.rows), c.path.c_str(),
                  c.decode_errors > 0
                      ? (" (" + std::to_string(c.decode_errors) + " undecodable skipped)").c_str()
                      : "");
            }
            for (const auto& [name, n] : r.unknown) {
              std::printf("%-22s skipped: %lld messages of an unknown type\n", name.c_str(),
                          static_cast<long long>(n));
            }
            return 0;
          }};
}

}  // namespace mbc::cli
