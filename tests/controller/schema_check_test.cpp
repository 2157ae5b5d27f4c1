// The fault bits against the schema as its readers see it: the text of
// lcmtypes/lcmt_controller_status.lcm (what Python, Java and lcm-spy read),
// not the generated C++ constants that controller/service static_asserts.
#include <cctype>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "mbc/controller/balance_controller.h"
#include "mbc/lcmt_controller_status.hpp"

namespace mbc {
namespace {

std::string ReadSource(const std::string& relative) {
  std::ifstream in(std::string(MBC_SOURCE_DIR) + "/" + relative);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Every match of re in text: group 1 -> group 2 as an integer.
std::map<std::string, long> Matches(const std::string& text, const std::regex& re) {
  std::map<std::string, long> out;
  for (std::sregex_iterator it(text.begin(), text.end(), re), end; it != end; ++it) {
    out[(*it)[1]] = std::stol((*it)[2]);
  }
  return out;
}

/// "JointAccelerations" -> "JOINT_ACCELERATIONS".
std::string UpperSnake(const std::string& camel) {
  std::string out;
  for (std::size_t i = 0; i < camel.size(); ++i) {
    if (i > 0 && std::isupper(static_cast<unsigned char>(camel[i]))) out += '_';
    out += static_cast<char>(std::toupper(static_cast<unsigned char>(camel[i])));
  }
  return out;
}

bool SingleBit(long v) { return v > 0 && (v & (v - 1)) == 0; }

TEST(SchemaCheck, EveryFaultBitTheControllerSetsIsInTheSchemaWithItsValue) {
  const std::string lcm = ReadSource("lcmtypes/lcmt_controller_status.lcm");
  const std::map<std::string, long> schema =
      Matches(lcm, std::regex(R"(const\s+int32_t\s+FAULT_(\w+)\s*=\s*(\d+)\s*;)"));
  ASSERT_GE(schema.size(), 7u);
  std::set<long> values;
  for (const auto& [fault, value] : schema) {
    EXPECT_TRUE(SingleBit(value)) << fault << " = " << value;
    EXPECT_TRUE(values.insert(value).second) << fault << " repeats the bit " << value;
  }

  // The core's bits: the enum as written, and the list of them the tick uses.
  const std::string header = ReadSource("controller/include/mbc/controller/balance_controller.h");
  const std::map<std::string, long> core =
      Matches(header, std::regex(R"(\bkFault(\w+)\s*=\s*(\d+)\s*,)"));
  ASSERT_EQ(core.size(), kFaultFlags.size());
  std::set<long> listed;
  for (FaultFlag f : kFaultFlags) listed.insert(f);
  std::set<std::string> set_by_someone;
  for (const auto& [flag, value] : core) {
    const std::string fault = UpperSnake(flag);
    ASSERT_EQ(schema.count(fault), 1u) << "kFault" << flag << " has no FAULT_" << fault;
    EXPECT_EQ(schema.at(fault), value) << fault;
    EXPECT_EQ(listed.count(value), 1u) << "kFault" << flag << " is not in kFaultFlags";
    set_by_someone.insert(fault);
  }

  // The service's bits, set by their schema names.
  const std::string service = ReadSource("controller/service/src/controller_service.cpp");
  const std::regex service_bit(R"(lcmt_controller_status::FAULT_(\w+))");
  for (std::sregex_iterator it(service.begin(), service.end(), service_bit), end; it != end; ++it) {
    set_by_someone.insert((*it)[1]);
  }
  // And no schema bit that nothing sets.
  for (const auto& [fault, value] : schema) {
    EXPECT_EQ(set_by_someone.count(fault), 1u)
        << "FAULT_" << fault << " (" << value << ") is never set";
  }
  EXPECT_EQ(schema.at("DEADLINE_MISS"), lcmt_controller_status::FAULT_DEADLINE_MISS);
  EXPECT_EQ(schema.at("JOINT_ACCELERATIONS"), 64);
}

}  // namespace
}  // namespace mbc
