#pragma once
// The test's side of a controller's bus (controller_service_test over UDP in
// a private namespace, controller_service_inline_test over memq://):
// publishes states sealed as mbc-sim does and keeps what comes back.

#include <cstdint>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "mbc/bus/channels.h"
#include "mbc/bus/inbox.h"
#include "mbc/bus/seal.h"
#include "mbc/lcmt_controller_status.hpp"
#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_robot_state.hpp"
#include "mbc/lcmt_text_status.hpp"

namespace mbc::testing {

struct ControllerPeer {
  lcm::LCM lcm;
  std::vector<lcmt_joint_command> commands;
  std::vector<lcmt_controller_status> statuses;
  std::vector<std::string> events;

  explicit ControllerPeer(const std::string& url) : lcm(url) {
    lcm.subscribe(bus::kCommandChannel, &ControllerPeer::OnCommand, this);
    lcm.subscribe(bus::kControllerStatusChannel, &ControllerPeer::OnStatus, this);
    lcm.subscribe(bus::kControllerEventsChannel, &ControllerPeer::OnEvent, this);
  }
  ControllerPeer(const ControllerPeer&) = delete;
  ControllerPeer& operator=(const ControllerPeer&) = delete;

  void OnCommand(const lcm::ReceiveBuffer* r, const std::string&) {
    lcmt_joint_command c;
    if (bus::DecodeExact(r->data, r->data_size, &c)) commands.push_back(c);
  }
  void OnStatus(const lcm::ReceiveBuffer* r, const std::string&) {
    lcmt_controller_status s;
    if (bus::DecodeExact(r->data, r->data_size, &s)) statuses.push_back(s);
  }
  void OnEvent(const lcm::ReceiveBuffer* r, const std::string&) {
    lcmt_text_status e;
    if (bus::DecodeExact(r->data, r->data_size, &e)) events.push_back(e.text);
  }
  /// Publishes a state with its crc32, as mbc-sim does; false when it did not encode.
  bool PublishState(lcmt_robot_state s) {
    std::uint8_t buf[1024];
    const int n = bus::EncodeSealed(&s, buf, sizeof(buf));
    if (n <= 0) return false;
    lcm.publish(bus::kStateChannel, buf, static_cast<unsigned>(n));
    return true;
  }
  bool HasEvent(const std::string& part) const {
    for (const std::string& e : events) {
      if (e.find(part) != std::string::npos) return true;
    }
    return false;
  }
};

}  // namespace mbc::testing
