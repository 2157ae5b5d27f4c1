#pragma once

#include <string>
#include <vector>

namespace mbc::run {

/// A private LCM bus: a network namespace whose only interface is loopback,
/// with a route for 224.0.0.0/4 on it (DESIGN.md). As root it is a named
/// namespace (`ip netns`, /run/netns/NAME) that other tools can join with
/// `--bus NAME`; without root it is an unprivileged user+network namespace of
/// this process, joined by `--bus pid:PID`.
class PrivateBus {
 public:
  /// Creates the bus and moves the calling process (call it before any
  /// thread starts) into it. Throws std::runtime_error with the reason.
  explicit PrivateBus(const std::string& name);
  ~PrivateBus();
  PrivateBus(const PrivateBus&) = delete;
  PrivateBus& operator=(const PrivateBus&) = delete;

  /// What to pass to `--bus` to attach another tool.
  const std::string& id() const { return id_; }
  /// One line telling a user how to attach other tools.
  std::string AttachHint() const;

 private:
  std::string id_;
  std::string netns_name_;  // empty when not a named namespace
};

/// Deletes the named namespaces /run/netns/PREFIX* that no process is in:
/// the buses of `mbc run`s that were killed with SIGKILL (which skips the
/// destructor that deletes them). Root only; returns the names removed.
/// Creating a bus holds the same lock (/run/mbc-bus.lock) from `ip netns add`
/// until its creator is in it, so a bus being set up is never taken for stale.
std::vector<std::string> RemoveStaleBuses(const std::string& prefix = "mbc-");

/// Moves the calling process into the bus `id` ("NAME" or "pid:PID"), before
/// any thread starts. "host" leaves it where it is. Throws std::runtime_error.
void AttachToBus(const std::string& id);

}  // namespace mbc::run
