// mbc push: one push, or a script of timed pushes, for a running system.
#include "cmd_push.h"

#include <chrono>
#include <cstdio>
#include <random>
#include <set>

#include <lcm/lcm-cpp.hpp>

#include "mbc/bus/channels.h"
#include "mbc/bus/inbox.h"
#include "mbc/bus/lcm_url.h"
#include "mbc/bus/netns.h"
#include "mbc/lcmt_push_request.hpp"
#include "mbc/lcmt_text_status.hpp"
#include "mbc/push/push_script.h"
#include "mbc/run/private_bus.h"

namespace mbc::cli {
namespace {

struct Answers {
  std::set<std::int64_t> accepted, rejected;
  std::vector<std::string> lines;
  void OnStatus(const lcm::ReceiveBuffer* r, const std::string&) {
    lcmt_text_status s;
    if (!bus::DecodeExact(r->data, r->data_size, &s) || s.source != "mbc-sim") return;
    // "push <id> accepted: ..." / "push <id> rejected: ..."
    long long id = 0;
    char verdict[16] = {};
    if (std::sscanf(s.text.c_str(), "push %lld %15s", &id, verdict) != 2) return;
    if (std::string(verdict).rfind("accepted", 0) == 0) accepted.insert(id);
    if (std::string(verdict).rfind("rejected", 0) == 0) rejected.insert(id);
    lines.push_back(s.text);
  }
};

}  // namespace

PushCommand::PushCommand(CLI::App* app) {
  cmd_ = app->add_subcommand("push",
                             "Apply a push (or a script of timed pushes) to a running simulator");
  cmd_->add_option("--bus", bus_, "Bus to join: the NAME printed by `mbc run`, or host")
      ->required();
  cmd_->add_option("--lcm-url", url_, "LCM URL (default: the mbc default)");
  cmd_->add_option("--script", script_,
                   "YAML push script (pushes: [{start_s, duration_s, force_n, body, point_m}])")
      ->check(CLI::ExistingFile);
  cmd_->add_option("--body", one_.body,
                   "Link to push, or com (the robot's centre of mass); default: the robot file's "
                   "push_body (torso on the biped)")
      ->capture_default_str();
  cmd_->add_option("--force", force_, "Force in world axes [N], e.g. 120,0,0")
      ->delimiter(',')
      ->expected(3);
  cmd_->add_option("--point", point_, "Point of application in the body frame [m]")
      ->delimiter(',')
      ->expected(3);
  cmd_->add_option("--duration", one_.duration_s, "Duration [s]")->capture_default_str();
  cmd_->add_option("--at", one_.start_s, "Simulation time to start [s] (default: on receipt)");
  cmd_->add_option("--run-id", run_id_, "Run to push (0: any)")->capture_default_str();
  cmd_->add_option("--wait", wait_s_, "Wait this long for the simulator's answers [s]")
      ->capture_default_str();
}

int PushCommand::Execute() {
  std::vector<push::PushSpec> pushes;
  if (!script_.empty()) {
    if (!force_.empty()) {
      std::fprintf(stderr, "mbc push: give either --script or --force, not both\n");
      return 2;
    }
    try {
      pushes = push::LoadPushScript(script_);
    } catch (const push::PushScriptError& e) {
      std::fprintf(stderr, "mbc push: %s\n", e.what());
      return 2;
    }
  } else {
    if (force_.size() != 3) {
      std::fprintf(stderr, "mbc push: --force fx,fy,fz (or --script FILE) is required\n");
      return 2;
    }
    for (int i = 0; i < 3; ++i) one_.force_n[i] = force_[i];
    if (point_.size() == 3) {
      for (int i = 0; i < 3; ++i) one_.point_m[i] = point_[i];
    }
    pushes.push_back(one_);
  }
  for (const push::PushSpec& p : pushes) {
    const std::string why = push::CheckPush(p);
    if (!why.empty()) {
      std::fprintf(stderr, "mbc push: %s\n", why.c_str());
      return 2;
    }
  }
  try {
    run::AttachToBus(bus_);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbc push: %s\n", e.what());
    return 2;
  }
  const std::string url = url_.empty() ? bus::kDefaultLcmUrl : url_;
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::fprintf(stderr, "mbc push: cannot open LCM at %s\n", url.c_str());
    return 2;
  }
  Answers answers;
  lcm.subscribe(bus::kSimStatusChannel, &Answers::OnStatus, &answers);
  std::mt19937_64 rng(std::random_device{}());
  const std::int64_t base = static_cast<std::int64_t>(rng() >> 24);
  for (std::size_t i = 0; i < pushes.size(); ++i) {
    const push::PushSpec& p = pushes[i];
    lcmt_push_request msg;
    msg.utime = std::chrono::duration_cast<std::chrono::microseconds>(
                    std::chrono::system_clock::now().time_since_epoch())
                    .count();
    msg.run_id = run_id_;
    msg.push_id = base + static_cast<std::int64_t>(i);
    msg.body = p.body;
    for (int k = 0; k < 3; ++k) {
      msg.point[k] = p.point_m[k];
      msg.force[k] = p.force_n[k];
    }
    msg.start_time = p.start_s;
    msg.duration = p.duration_s;
    lcm.publish(bus::kPushChannel, &msg);
    std::printf("sent push %lld: %s, force (%g, %g, %g) N for %g s, %s\n",
                static_cast<long long>(msg.push_id),
                p.body.empty() ? "the robot's push_body" : p.body.c_str(), p.force_n[0],
                p.force_n[1], p.force_n[2], p.duration_s,
                p.start_s < 0 ? "now" : ("at t = " + std::to_string(p.start_s) + " s").c_str());
  }
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s_);
  while (answers.accepted.size() + answers.rejected.size() < pushes.size() &&
         std::chrono::steady_clock::now() < end) {
    lcm.handleTimeout(20);
  }
  for (const std::string& line : answers.lines) std::printf("mbc-sim: %s\n", line.c_str());
  if (!answers.rejected.empty()) return 1;
  if (answers.accepted.size() < pushes.size()) {
    std::fprintf(stderr,
                 "mbc push: no answer from mbc-sim for %zu push(es) within %g s (is it running on "
                 "bus %s?)\n",
                 pushes.size() - answers.accepted.size(), wait_s_, bus_.c_str());
    return 3;
  }
  return 0;
}

}  // namespace mbc::cli
