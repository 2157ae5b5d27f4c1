#include "mbc/record/recorder.h"

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "mbc/process/spawn.h"
#include "mbc/record/log_gaps.h"

namespace mbc::record {
namespace {

using Clock = std::chrono::steady_clock;

/// The sequence check of the recorded log on stdout; the exit status.
int Report(const std::string& path, bool recorder_failed) {
  LogGapReport report;
  try {
    report = CheckLogGaps(path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbc record: %s\n", e.what());
    return 2;
  }
  std::printf("%s: %lld events\n%s", path.c_str(), static_cast<long long>(report.events),
              FormatGapReport(report).c_str());
  if (report.events == 0) {
    std::printf("nothing recorded: the bus was silent (is it the right --bus?)\n");
    return recorder_failed ? 2 : 1;
  }
  std::printf("%s\n",
              report.complete() ? "complete: no sequence gaps" : "INCOMPLETE: sequence gaps");
  if (recorder_failed) return 2;
  return report.complete() ? 0 : 1;
}

int RecordBuiltin(const RecordOptions& opt, const std::atomic<bool>* interrupt) {
  lcm::LCM lcm(opt.lcm_url);
  if (!lcm.good()) {
    std::fprintf(stderr, "mbc record: cannot open LCM at %s\n", opt.lcm_url.c_str());
    return 2;
  }
  {
    lcm::LogFile file(opt.out_path, "w");
    if (!file.good()) {
      std::fprintf(stderr, "mbc record: cannot write %s\n", opt.out_path.c_str());
      return 2;
    }
    LogWriter writer(&lcm, &file);
    std::fprintf(
        stderr, "mbc record: recording %s to %s in-process (%s)\n", opt.lcm_url.c_str(),
        opt.out_path.c_str(),
        opt.duration_s > 0 ? (std::to_string(opt.duration_s) + " s").c_str() : "Ctrl-C stops");
    const auto start = Clock::now();
    const bool tty = isatty(STDERR_FILENO) != 0 && !opt.quiet;
    auto last_progress = start;
    for (;;) {
      if (interrupt != nullptr && interrupt->load()) break;
      const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
      if (opt.duration_s > 0 && elapsed >= opt.duration_s) break;
      lcm.handleTimeout(20);
      if (tty && Clock::now() - last_progress > std::chrono::milliseconds(500)) {
        last_progress = Clock::now();
        std::fprintf(stderr, "\rmbc record: %.1f s, %lld messages", elapsed,
                     static_cast<long long>(writer.messages()));
      }
    }
    // Drain what is still queued or in the socket, until 100 ms pass without
    // a message (at most 3 s, within the 5 s mbc run waits): a logger that
    // was descheduled may be well behind the processes that just stopped.
    const auto drain_end = Clock::now() + std::chrono::seconds(3);
    while (Clock::now() < drain_end && lcm.handleTimeout(100) > 0) {
    }
    if (tty) std::fprintf(stderr, "\n");
  }
  return Report(opt.out_path, false);
}

}  // namespace

LogWriter::LogWriter(lcm::LCM* lcm, lcm::LogFile* file) : lcm_(lcm), file_(file) {
  subscription_ = lcm_->subscribe(".*", &LogWriter::Handle, this);
  subscription_->setQueueCapacity(0);
}

LogWriter::~LogWriter() { lcm_->unsubscribe(subscription_); }

void LogWriter::Handle(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  lcm::LogEvent ev{};
  ev.eventnum = n_++;
  ev.timestamp = rbuf->recv_utime;
  ev.channel = channel;
  ev.datalen = static_cast<int32_t>(rbuf->data_size);
  ev.data = rbuf->data;
  file_->writeEvent(&ev);
}

int RecordBus(const RecordOptions& opt, const std::atomic<bool>* interrupt) {
  if (opt.builtin) return RecordBuiltin(opt, interrupt);
  std::vector<std::string> argv = {opt.logger_exe, "-q", "-f", "--lcm-url=" + opt.lcm_url,
                                   opt.out_path};
  // Its own process group: Ctrl-C reaches mbc record only, which stops the
  // logger in order (SIGINT makes lcm-logger flush and close the file).
  process::SpawnOptions spawn;
  spawn.new_process_group = true;
  process::Child logger;
  try {
    logger = process::Spawn(argv, spawn);
  } catch (const process::SpawnError& e) {
    std::fprintf(stderr, "mbc record: %s\n", e.what());
    return 2;
  }
  const auto start = Clock::now();
  // lcm-logger has joined the group once it has run for a moment without failing.
  if (logger.WaitFor(0.3)) {
    std::fprintf(stderr, "mbc record: %s stopped at start (status %d)\n", opt.logger_exe.c_str(),
                 logger.exit_code());
    return 2;
  }
  std::fprintf(
      stderr, "mbc record: recording %s to %s (%s)\n", opt.lcm_url.c_str(), opt.out_path.c_str(),
      opt.duration_s > 0 ? (std::to_string(opt.duration_s) + " s").c_str() : "Ctrl-C stops");
  const bool tty = isatty(STDERR_FILENO) != 0;
  auto last_progress = Clock::now();
  bool logger_died = false;
  for (;;) {
    if (interrupt != nullptr && interrupt->load()) break;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    if (opt.duration_s > 0 && elapsed >= opt.duration_s + 0.3) break;
    if (logger.Poll()) {
      logger_died = true;
      break;
    }
    if (!opt.quiet && tty && Clock::now() - last_progress > std::chrono::milliseconds(500)) {
      last_progress = Clock::now();
      std::fprintf(stderr, "\rmbc record: %.1f s", elapsed - 0.3);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!opt.quiet && tty) std::fprintf(stderr, "\n");
  if (!logger_died) {
    logger.Stop(SIGINT, 5.0);
  } else {
    std::fprintf(stderr, "mbc record: %s stopped during the recording (status %d)\n",
                 opt.logger_exe.c_str(), logger.exit_code());
  }
  return Report(opt.out_path, logger_died);
}

}  // namespace mbc::record
