// The flattened field lists against the .lcm schema files, and fingerprints
// against the generated classes.
#include "mbc/msgs/message_types.h"

#include <fstream>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>

#include "message_fill.h"

namespace mbc::msgs {
namespace {

/// Field names of one .lcm file, arrays expanded row-major: an independent
/// reading of the schema.
std::vector<std::string> SchemaFieldNames(const std::string& type) {
  std::ifstream in(std::string(MBC_SOURCE_DIR) + "/lcmtypes/" + type + ".lcm");
  EXPECT_TRUE(in.good()) << type;
  std::vector<std::string> names;
  const std::regex field(
      R"(^\s*(int8_t|int16_t|int32_t|int64_t|float|double|boolean|string|byte)\s+(\w+)((\[\d+\])*)\s*;)");
  std::string line;
  while (std::getline(in, line)) {
    std::smatch m;
    if (!std::regex_search(line, m, field)) continue;
    std::vector<std::string> expanded = {m[2].str()};
    const std::regex dim(R"(\[(\d+)\])");
    const std::string dims = m[3].str();
    for (auto it = std::sregex_iterator(dims.begin(), dims.end(), dim);
         it != std::sregex_iterator(); ++it) {
      std::vector<std::string> next;
      for (const std::string& prefix : expanded) {
        for (int i = 0; i < std::stoi((*it)[1].str()); ++i)
          next.push_back(prefix + "_" + std::to_string(i));
      }
      expanded = next;
    }
    names.insert(names.end(), expanded.begin(), expanded.end());
  }
  return names;
}

template <class Msg>
void CheckType(const std::string& type_name, std::uint32_t seed) {
  SCOPED_TRACE(type_name);
  Msg m{};
  mbc::testing::Filler(seed).Fill(m);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  ASSERT_EQ(m.encode(bytes.data(), 0, static_cast<int>(bytes.size())),
            static_cast<int>(bytes.size()));

  ASSERT_EQ(Fingerprint(bytes.data(), bytes.size()), Msg::getHash());
  const MessageType* type = FindType(bytes.data(), bytes.size());
  ASSERT_NE(type, nullptr);
  EXPECT_EQ(type->name, "mbc." + type_name);

  std::vector<Field> fields;
  ASSERT_TRUE(type->flatten(bytes.data(), bytes.size(), &fields));
  std::vector<std::string> names;
  for (const Field& f : fields) names.push_back(f.name);
  EXPECT_EQ(names, SchemaFieldNames(type_name));
  EXPECT_EQ(fields[0].name, "utime");
  EXPECT_EQ(fields[0].integer, m.utime);

  // Truncated and padded messages do not decode.
  EXPECT_TRUE(type->decodes(bytes.data(), bytes.size()));
  EXPECT_FALSE(type->decodes(bytes.data(), bytes.size() - 1));
  EXPECT_FALSE(type->flatten(bytes.data(), bytes.size() - 1, &fields));
  EXPECT_TRUE(fields.empty());
  bytes.push_back(0);
  EXPECT_FALSE(type->flatten(bytes.data(), bytes.size(), &fields));
}

TEST(MessageTypes, FieldListsMatchTheSchemaFiles) {
  CheckType<lcmt_robot_state>("lcmt_robot_state", 1);
  CheckType<lcmt_joint_command>("lcmt_joint_command", 2);
  CheckType<lcmt_controller_status>("lcmt_controller_status", 3);
  CheckType<lcmt_sim_truth>("lcmt_sim_truth", 4);
  CheckType<lcmt_sensors>("lcmt_sensors", 5);
  CheckType<lcmt_push_request>("lcmt_push_request", 6);
  CheckType<lcmt_text_status>("lcmt_text_status", 7);
  CheckType<lcmt_estimate>("lcmt_estimate", 8);
  EXPECT_EQ(KnownTypes().size(), 8u);
}

TEST(MessageTypes, ValuesAndSequence) {
  lcmt_robot_state s{};
  mbc::testing::Filler(7).Fill(s);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(s.getEncodedSize()));
  s.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  const MessageType* type = FindType(bytes.data(), bytes.size());
  ASSERT_NE(type, nullptr);
  std::vector<Field> fields;
  ASSERT_TRUE(type->flatten(bytes.data(), bytes.size(), &fields));
  ASSERT_EQ(fields.size(), 3u + 19u + 18u + 2u + 1u);
  for (int i = 0; i < 19; ++i) {
    EXPECT_EQ(fields[3 + i].kind, Field::Kind::kReal);
    EXPECT_EQ(fields[3 + i].real, s.q[i]);
    EXPECT_EQ(std::strtod(FormatValue(fields[3 + i]).c_str(), nullptr), s.q[i])
        << "17 digits read back";
  }
  EXPECT_EQ(fields[40].integer, s.foot_contact[0]);
  std::int64_t run_id = 0, seq = 0;
  ASSERT_TRUE(type->sequence(bytes.data(), bytes.size(), &run_id, &seq));
  EXPECT_EQ(run_id, s.run_id);
  EXPECT_EQ(seq, s.seq);
}

TEST(MessageTypes, GarbageAndShortMessages) {
  const std::uint8_t garbage[16] = {0xde, 0xad, 0xbe, 0xef, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  EXPECT_EQ(FindType(garbage, sizeof(garbage)), nullptr);
  EXPECT_FALSE(Fingerprint(garbage, 7).has_value());
  EXPECT_EQ(FindType(garbage, 0), nullptr);
  // Right fingerprint, body missing.
  const std::int64_t h = lcmt_robot_state::getHash();
  std::uint8_t head[8];
  for (int i = 0; i < 8; ++i)
    head[i] = static_cast<std::uint8_t>(static_cast<std::uint64_t>(h) >> (56 - 8 * i));
  const MessageType* type = FindType(head, sizeof(head));
  ASSERT_NE(type, nullptr);
  std::vector<Field> fields;
  EXPECT_FALSE(type->flatten(head, sizeof(head), &fields));
}

}  // namespace
}  // namespace mbc::msgs
