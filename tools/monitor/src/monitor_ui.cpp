#include "mbc/monitor/monitor_ui.h"

#include <curses.h>
#include <langinfo.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <clocale>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <map>
#include <set>

namespace mbc::monitor {
namespace {

std::int64_t WallNowUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// Subscribes every channel and feeds the table. The LCM receive buffer's
/// time stamp is taken when the datagram arrived, not when it is handled.
struct Feeder {
  ChannelTable* table;
  void Handle(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    table->OnMessage(channel, rbuf->recv_utime, rbuf->data, rbuf->data_size);
  }
};

/// Every channel, with an unbounded queue: LCM's default of 30 queued
/// messages per subscription would drop arrivals while the screen is drawn
/// and bias the rates low.
void Subscribe(lcm::LCM* lcm, Feeder* feeder) {
  lcm->subscribe(".*", &Feeder::Handle, feeder)->setQueueCapacity(0);
}

/// Handles every message that is waiting, and waits at most timeout_ms for
/// the first; also returns when stdin becomes readable (watch_stdin).
void Pump(lcm::LCM* lcm, int timeout_ms, bool watch_stdin) {
  pollfd fds[2] = {{lcm->getFileno(), POLLIN, 0}, {STDIN_FILENO, POLLIN, 0}};
  if (poll(fds, watch_stdin ? 2 : 1, std::max(timeout_ms, 0)) <= 0) return;
  for (int i = 0; i < 100000 && lcm->handleTimeout(0) > 0; ++i) {
  }
}

std::string Fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}

class Ui {
 public:
  Ui(lcm::LCM* lcm, const MonitorOptions& opt) : lcm_(lcm), opt_(opt), table_(opt.window_s) {
    const char* cs = nl_langinfo(CODESET);
    utf8_ = cs != nullptr && std::strcmp(cs, "UTF-8") == 0;
  }

  int Run(const std::atomic<bool>* interrupt) {
    Feeder feeder{&table_};
    Subscribe(lcm_, &feeder);
    initscr();
    cbreak();
    noecho();
    keypad(stdscr, TRUE);
    set_escdelay(50);  // Esc goes back at once
    nodelay(stdscr, TRUE);
    curs_set(0);
    const auto period = std::chrono::microseconds(static_cast<std::int64_t>(1e6 / opt_.refresh_hz));
    auto next = std::chrono::steady_clock::now();
    while (!quit_ && !(interrupt != nullptr && interrupt->load())) {
      const auto now = std::chrono::steady_clock::now();
      if (now >= next) {
        next = now + period;
        Sample();
        Draw();
      }
      const int wait_ms = static_cast<int>(
          std::chrono::duration_cast<std::chrono::milliseconds>(next - now).count());
      Pump(lcm_, wait_ms, true);
      for (int ch = getch(); ch != ERR; ch = getch()) Key(ch);
    }
    endwin();
    return 0;
  }

 private:
  enum class View { kTable, kFields };

  void Sample() {
    if (paused_) return;
    snapshot_ = table_.Snapshot(WallNowUs());
    if (view_ == View::kFields) {
      table_.LatestFields(channel_, &fields_);
      for (const msgs::Field& f : fields_) {
        auto it = history_.find(f.name);
        if (it == history_.end()) continue;
        it->second.push_back(f.AsDouble());
        while (it->second.size() > 400) it->second.pop_front();
      }
    }
  }

  int SelectedRow() const {
    for (std::size_t i = 0; i < snapshot_.size(); ++i) {
      if (snapshot_[i].channel == channel_) return static_cast<int>(i);
    }
    return snapshot_.empty() ? -1 : 0;
  }

  void Key(int ch) {
    if (help_) {
      help_ = false;
      return;
    }
    if (ch == 'q' || ch == 'Q') quit_ = true;
    if (ch == '?' || ch == 'h') help_ = true;
    if (ch == 'p') paused_ = !paused_;
    if (ch == 'r') table_.ResetCounters();
    if (view_ == View::kTable) {
      int row = SelectedRow();
      const int n = static_cast<int>(snapshot_.size());
      if (ch == KEY_UP && row > 0) --row;
      if (ch == KEY_DOWN && row + 1 < n) ++row;
      if (ch == KEY_HOME) row = 0;
      if (ch == KEY_END) row = n - 1;
      if (row >= 0 && row < n) channel_ = snapshot_[row].channel;
      if ((ch == '\n' || ch == KEY_ENTER || ch == '\r' || ch == KEY_RIGHT) && row >= 0) {
        view_ = View::kFields;
        field_cursor_ = 0;
        history_.clear();
        table_.LatestFields(channel_, &fields_);
      }
    } else {
      const int n = static_cast<int>(fields_.size());
      if (ch == KEY_UP && field_cursor_ > 0) --field_cursor_;
      if (ch == KEY_DOWN && field_cursor_ + 1 < n) ++field_cursor_;
      if (ch == KEY_PPAGE) field_cursor_ = std::max(0, field_cursor_ - 10);
      if (ch == KEY_NPAGE) field_cursor_ = std::min(std::max(n - 1, 0), field_cursor_ + 10);
      if (ch == KEY_HOME) field_cursor_ = 0;
      if (ch == KEY_END) field_cursor_ = std::max(n - 1, 0);
      if ((ch == ' ' || ch == '\n' || ch == '\r' || ch == KEY_ENTER) && field_cursor_ < n &&
          fields_[field_cursor_].is_numeric()) {
        const std::string& name = fields_[field_cursor_].name;
        if (history_.count(name) != 0) {
          history_.erase(name);
        } else {
          history_[name];
        }
      }
      if (ch == 'c') history_.clear();
      if (ch == 27 || ch == KEY_BACKSPACE || ch == KEY_LEFT || ch == 127 || ch == 8)
        view_ = View::kTable;
    }
  }

  void Title(const std::string& text) {
    attron(A_BOLD);
    mvaddnstr(0, 0, text.c_str(), COLS);
    attroff(A_BOLD);
  }

  void Footer(const std::string& text) {
    attron(A_REVERSE);
    mvaddnstr(LINES - 1, 0,
              (text + std::string(static_cast<std::size_t>(std::max(COLS, 1)), ' ')).c_str(), COLS);
    attroff(A_REVERSE);
  }

  void Draw() {
    erase();
    if (view_ == View::kTable) {
      DrawTable();
    } else {
      DrawFields();
    }
    if (help_) DrawHelp();
    refresh();
  }

  void DrawTable() {
    Title("mbc monitor  " + opt_.url + "  " + std::to_string(snapshot_.size()) + " channels, " +
          Fmt("%.0f s", opt_.window_s) + " window" + (paused_ ? "  [PAUSED]" : ""));
    char line[512];
    std::snprintf(line, sizeof(line), "  %-24s %-28s %10s %10s %10s %9s %10s %8s", "CHANNEL",
                  "TYPE", "RATE Hz", "JITTER ms", "kB/s", "AGE s", "MSGS", "ERRORS");
    attron(A_UNDERLINE);
    mvaddnstr(1, 0, line, COLS);
    attroff(A_UNDERLINE);
    const int selected = SelectedRow();
    if (snapshot_.empty()) mvaddnstr(3, 2, "(no messages yet: the bus is silent)", COLS - 2);
    for (std::size_t i = 0; i < snapshot_.size() && static_cast<int>(i) + 2 < LINES - 1; ++i) {
      const ChannelSnapshot& s = snapshot_[i];
      std::string type = s.type;
      if (type == "?") {
        char fp[32];
        std::snprintf(fp, sizeof(fp), "? 0x%016llx",
                      static_cast<unsigned long long>(s.fingerprint));
        type = fp;
      }
      std::snprintf(line, sizeof(line),
                    "%c %-24.24s %-28.28s %10.1f %10.3f %10.2f %9.3f %10lld %8lld",
                    static_cast<int>(i) == selected ? '>' : ' ', s.channel.c_str(), type.c_str(),
                    s.rate_hz, s.jitter_ms, s.bandwidth_Bps / 1000.0, s.age_s < 0 ? 0.0 : s.age_s,
                    static_cast<long long>(s.count), static_cast<long long>(s.decode_errors));
      if (static_cast<int>(i) == selected) attron(A_REVERSE);
      mvaddnstr(static_cast<int>(i) + 2, 0, line, COLS);
      if (static_cast<int>(i) == selected) attroff(A_REVERSE);
    }
    Footer(" Up/Down select  Enter fields  r reset counters  p pause  ? help  q quit");
  }

  std::string Sparkline(const std::deque<double>& h, int width, double* lo, double* hi) const {
    static const char* kBlocks[] = {"\u2581", "\u2582", "\u2583", "\u2584",
                                    "\u2585", "\u2586", "\u2587", "\u2588"};
    static const char kAscii[] = "_.-~=+*#";
    const std::size_t n = std::min(h.size(), static_cast<std::size_t>(std::max(width, 0)));
    *lo = INFINITY;
    *hi = -INFINITY;
    for (std::size_t i = h.size() - n; i < h.size(); ++i) {
      if (!std::isfinite(h[i])) continue;
      *lo = std::min(*lo, h[i]);
      *hi = std::max(*hi, h[i]);
    }
    std::string out;
    for (std::size_t i = h.size() - n; i < h.size(); ++i) {
      int level = 0;
      if (std::isfinite(h[i]) && *hi > *lo)
        level = static_cast<int>(std::lround((h[i] - *lo) / (*hi - *lo) * 7.0));
      if (std::isfinite(h[i]) && *hi == *lo) level = 3;
      level = std::clamp(level, 0, 7);
      if (utf8_) {
        out += kBlocks[level];
      } else {
        out += kAscii[level];
      }
    }
    return out;
  }

  void DrawFields() {
    const int row = SelectedRow();
    const ChannelSnapshot* s =
        row >= 0 && row < static_cast<int>(snapshot_.size()) ? &snapshot_[row] : nullptr;
    Title(channel_ + "  " + (s != nullptr ? s->type : "?") +
          (s != nullptr ? Fmt("  %.1f Hz", s->rate_hz) + "  " + std::to_string(s->count) +
                              " msgs  " + std::to_string(s->decode_errors) + " decode errors"
                        : std::string()) +
          (paused_ ? "  [PAUSED]" : ""));
    const int top = 2;
    const int rows = std::max(LINES - top - 1, 1);
    if (fields_.empty()) mvaddnstr(top, 2, "(no decodable message on this channel yet)", COLS - 2);
    field_cursor_ = std::min(field_cursor_, std::max(static_cast<int>(fields_.size()) - 1, 0));
    int first = std::max(0, field_cursor_ - rows / 2);
    first = std::min(first, std::max(0, static_cast<int>(fields_.size()) - rows));
    char line[256];
    for (int i = 0; i < rows && first + i < static_cast<int>(fields_.size()); ++i) {
      const msgs::Field& f = fields_[first + i];
      std::string value =
          f.kind == msgs::Field::Kind::kReal ? Fmt("% .6g", f.real) : msgs::FormatValue(f);
      std::snprintf(line, sizeof(line), "%s %-24.24s %s",
                    history_.count(f.name) != 0 ? "[*]" : "   ", f.name.c_str(), value.c_str());
      const bool cursor = first + i == field_cursor_;
      if (cursor) attron(A_REVERSE);
      mvaddnstr(top + i, 0, line, std::min(COLS, 50));
      if (cursor) attroff(A_REVERSE);
    }
    // Sparklines of the picked fields on the right.
    const int x0 = 52;
    const int width = COLS - x0 - 1;
    int y = top;
    if (width > 10) {
      if (history_.empty()) {
        mvaddnstr(y, x0, "Space on a numeric field: live sparkline", width);
      }
      for (const auto& [name, h] : history_) {
        if (y + 1 >= LINES - 1) break;
        double lo = 0, hi = 0;
        const std::string spark = Sparkline(h, width, &lo, &hi);
        const std::string label =
            name + (h.empty() ? std::string()
                              : "  last " + Fmt("%.6g", h.back()) + "  min " + Fmt("%.6g", lo) +
                                    "  max " + Fmt("%.6g", hi));
        mvaddnstr(y, x0, label.c_str(), width);
        mvaddstr(y + 1, x0, spark.c_str());
        y += 3;
      }
    }
    Footer(
        " Up/Down PgUp/PgDn move  Space plot field  c clear plots  Esc back  p pause  ? help  q "
        "quit");
  }

  void DrawHelp() {
    static const char* kLines[] = {
        "mbc monitor: keys",
        "",
        "Channel table",
        "  Up/Down, Home/End   select a channel",
        "  Enter or Right      show its decoded fields",
        "  r                   reset the counters",
        "Field view",
        "  Up/Down, PgUp/PgDn  move",
        "  Space or Enter      live sparkline of a numeric field (again: remove)",
        "  c                   remove all sparklines",
        "  Esc, Left, Bksp     back to the table",
        "Everywhere",
        "  p                   pause the display (the counting goes on)",
        "  ?                   this help (any key closes it)",
        "  q                   quit",
        "",
        "Rate and bandwidth over the last window; jitter = standard deviation",
        "of the intervals between arrivals. Types are found by fingerprint;",
        "a message of no known type, or one that does not decode, counts as a",
        "decode error of its channel. Sparklines sample at the refresh rate.",
    };
    const int h = static_cast<int>(sizeof(kLines) / sizeof(kLines[0])) + 2;
    const int w = 76;
    const int y0 = std::max(0, (LINES - h) / 2);
    const int x0 = std::max(0, (COLS - w) / 2);
    for (int i = 0; i < h; ++i) {
      mvaddnstr(y0 + i, x0, std::string(static_cast<std::size_t>(w), ' ').c_str(),
                std::max(0, COLS - x0));
    }
    for (int i = 0; i < h - 2; ++i)
      mvaddnstr(y0 + 1 + i, x0 + 2, kLines[i], std::max(0, COLS - x0 - 2));
  }

  lcm::LCM* lcm_;
  MonitorOptions opt_;
  ChannelTable table_;
  std::vector<ChannelSnapshot> snapshot_;
  std::vector<msgs::Field> fields_;
  std::map<std::string, std::deque<double>> history_;
  std::string channel_;
  View view_ = View::kTable;
  int field_cursor_ = 0;
  bool utf8_ = false;
  bool quit_ = false;
  bool help_ = false;
  bool paused_ = false;
};

}  // namespace

int RunMonitorUi(lcm::LCM* lcm, const MonitorOptions& options, const std::atomic<bool>* interrupt) {
  if (isatty(STDIN_FILENO) == 0 || isatty(STDOUT_FILENO) == 0) {
    std::fprintf(stderr, "mbc monitor: needs a terminal (use --once --json for scripts)\n");
    return 2;
  }
  std::setlocale(LC_ALL, "");
  Ui ui(lcm, options);
  return ui.Run(interrupt);
}

std::vector<ChannelSnapshot> ListenOnce(lcm::LCM* lcm, double duration_s, double window_s,
                                        const std::atomic<bool>* interrupt,
                                        const std::function<void()>& listening) {
  ChannelTable table(window_s);
  Feeder feeder{&table};
  Subscribe(lcm, &feeder);
  if (listening) listening();
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s);
  for (auto now = std::chrono::steady_clock::now(); now < end;
       now = std::chrono::steady_clock::now()) {
    if (interrupt != nullptr && interrupt->load()) break;
    const int ms =
        static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(end - now).count());
    Pump(lcm, std::min(ms + 1, 100), false);
  }
  for (int i = 0; i < 100000 && lcm->handleTimeout(0) > 0; ++i) {
  }
  return table.Snapshot(WallNowUs());
}

}  // namespace mbc::monitor
