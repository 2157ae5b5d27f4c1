#pragma once

#include <string>

namespace mbc::bus {

/// Moves the calling process (call it before any thread starts) into a new
/// network namespace whose only interface is loopback, brought up, with a
/// route for 224.0.0.0/4 on it, so that LCM multicast never leaves the host.
/// As root it unshares the network namespace alone; otherwise it also
/// unshares a user namespace mapping the caller to root inside. Returns false
/// and sets *error when the kernel refuses.
bool EnterPrivateNetwork(std::string* error);

/// Sets up loopback and the multicast route in the current namespace
/// (used after entering a fresh one). Returns false and sets *error on failure.
bool ConfigureLoopbackMulticast(std::string* error);

/// True when every network interface visible to this process is a loopback
/// interface, i.e. multicast cannot reach another host.
bool IsLoopbackOnlyNetwork();

}  // namespace mbc::bus
