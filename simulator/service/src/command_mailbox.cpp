#include "mbc/sim_service/command_mailbox.h"

#include <algorithm>
#include <chrono>

#include "mbc/bus/monotonic_clock.h"

namespace mbc {
namespace sim {

void CommandMailbox::set_run_id(std::int64_t run_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  checker_.set_run_id(run_id);
}

void CommandMailbox::set_effort_limits(const std::array<double, kCommandJoints>& limits) {
  std::lock_guard<std::mutex> lock(mutex_);
  checker_.set_effort_limits(limits);
}

void CommandMailbox::NotePublished(std::int64_t seq, std::int64_t utime) {
  std::lock_guard<std::mutex> lock(mutex_);
  checker_.NotePublished(seq, utime);
}

void CommandMailbox::OnCommand(const void* data, std::size_t size) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++commands_received_;
  CommandRejection why{};
  if (!checker_.Check(data, size, &msg_, &why)) {
    ++rejections_.commands[static_cast<int>(why)];
    rejections_.last_seq[static_cast<int>(why)] = msg_.seq;
    return;
  }
  command_.valid = true;
  command_.run_id = msg_.run_id;
  command_.seq = msg_.seq;
  command_.utime = msg_.utime;
  command_.mode = msg_.mode;
  command_.received_ns = bus::MonotonicNs();
  std::copy(std::begin(msg_.tau), std::end(msg_.tau), command_.tau.begin());
  ++command_version_;
  cv_.notify_all();
}

void CommandMailbox::OnPush(const void* data, std::size_t size) {
  PushMail mail;
  const bool decoded = DecodePush(data, size, &mail);
  std::lock_guard<std::mutex> lock(mutex_);
  if (!decoded) {
    ++rejections_.pushes_undecodable;
    return;
  }
  if (num_pushes_ >= kMaxQueuedPushes) {
    ++rejections_.pushes_overflowed;
    return;
  }
  pushes_[static_cast<std::size_t>(num_pushes_++)] = mail;
}

void CommandMailbox::Latest(CommandMail* out, std::int64_t* out_version) const {
  std::lock_guard<std::mutex> lock(mutex_);
  *out = command_;
  *out_version = command_version_;
}

bool CommandMailbox::WaitNewer(std::int64_t version, std::int64_t timeout_ns) {
  std::unique_lock<std::mutex> lock(mutex_);
  return cv_.wait_for(lock, std::chrono::nanoseconds(timeout_ns),
                      [&] { return command_version_ > version; });
}

int CommandMailbox::TakePushes(PushMail* out, int capacity) {
  std::lock_guard<std::mutex> lock(mutex_);
  const int n = std::min(num_pushes_, capacity);
  std::copy(pushes_.begin(), pushes_.begin() + n, out);
  num_pushes_ = 0;
  return n;
}

void CommandMailbox::Rejections(MailboxRejections* out) const {
  std::lock_guard<std::mutex> lock(mutex_);
  *out = rejections_;
}

std::int64_t CommandMailbox::commands_received() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return commands_received_;
}

}  // namespace sim
}  // namespace mbc
