// tools/python/mbc_log.py, run by the virtual environment's python3 with
// PyPI's lcm, against messages encoded here by the generated C++ classes:
// every field of every event comes back with the value written, events are
// grouped by channel in log order, and bytes that are no known type are
// counted as undecoded.
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "log_test_util.h"
#include "message_fill.h"
#include "run_command.h"

namespace {

using nlohmann::json;

std::string Quote(const std::string& s) { return "'" + s + "'"; }

class PythonLog : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        std::filesystem::temp_directory_path() / ("mbc_python_log_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    log_ = (dir_ / "log.lcm").string();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  /// mbc_log.py --json on the log: its JSON, or a failure with what it printed.
  json ReadBack() {
    const auto r = mbc::testing::RunCommand(Quote(MBC_VENV_PYTHON) + " " + Quote(MBC_LOG_SCRIPT) +
                                                " --json --types " + Quote(MBC_PYTHON_TYPES_DIR) +
                                                " " + Quote(log_),
                                            /*merge_stderr=*/false);
    EXPECT_EQ(r.status, 0) << r.output.substr(0, 2000);
    return json::parse(r.output);
  }

  std::filesystem::path dir_;
  std::string log_;
};

TEST_F(PythonLog, EveryFieldAsWrittenGroupedByChannel) {
  mbc::testing::Filler fill(7);
  std::vector<mbc::lcmt_robot_state> states(25);
  std::vector<mbc::lcmt_joint_command> commands(24);
  mbc::lcmt_text_status text{};
  {
    mbc::testing::LogWriter w(log_);
    fill.Fill(text);
    w.Write("MBC_TEXT", 1000, text);
    for (std::size_t i = 0; i < states.size(); ++i) {
      fill.Fill(states[i]);
      w.Write("MBC_STATE", 2000 + 1000 * static_cast<std::int64_t>(i), states[i]);
      if (i < commands.size()) {
        fill.Fill(commands[i]);
        w.Write("MBC_COMMAND", 2500 + 1000 * static_cast<std::int64_t>(i), commands[i]);
      }
    }
    const char garbage[] = "not a message of any type";
    w.Raw("MBC_STATE", 90000, garbage, sizeof(garbage));
  }

  const json out = ReadBack();
  const json& state = out["channels"]["MBC_STATE"];
  ASSERT_EQ(state["type"], "lcmt_robot_state");
  ASSERT_EQ(state["utime"].size(), states.size());
  for (std::size_t i = 0; i < states.size(); ++i) {
    const auto& s = states[i];
    EXPECT_EQ(state["utime"][i].get<std::int64_t>(), s.utime);
    EXPECT_EQ(state["run_id"][i].get<std::int64_t>(), s.run_id);
    EXPECT_EQ(state["seq"][i].get<std::int64_t>(), s.seq);
    EXPECT_EQ(state["crc32"][i].get<std::int32_t>(), s.crc32);
    ASSERT_EQ(state["q"][i].size(), 19u);
    for (int k = 0; k < 19; ++k) EXPECT_EQ(state["q"][i][k].get<double>(), s.q[k]);
    ASSERT_EQ(state["v"][i].size(), 18u);
    for (int k = 0; k < 18; ++k) EXPECT_EQ(state["v"][i][k].get<double>(), s.v[k]);
    for (int k = 0; k < 2; ++k)
      EXPECT_EQ(state["foot_contact"][i][k].get<bool>(), s.foot_contact[k] != 0);
    // The logger's receive time, from the log's first event.
    EXPECT_DOUBLE_EQ(state["log_time_s"][i].get<double>(), 1e-3 * (1.0 + static_cast<double>(i)));
  }

  const json& command = out["channels"]["MBC_COMMAND"];
  ASSERT_EQ(command["type"], "lcmt_joint_command");
  ASSERT_EQ(command["seq"].size(), commands.size());
  for (std::size_t i = 0; i < commands.size(); ++i) {
    EXPECT_EQ(command["seq"][i].get<std::int64_t>(), commands[i].seq);
    EXPECT_EQ(command["mode"][i].get<int>(), commands[i].mode);
    for (int k = 0; k < 12; ++k) EXPECT_EQ(command["tau"][i][k].get<double>(), commands[i].tau[k]);
  }

  const json& t = out["channels"]["MBC_TEXT"];
  ASSERT_EQ(t["type"], "lcmt_text_status");
  EXPECT_EQ(t["source"][0], text.source);
  EXPECT_EQ(t["text"][0], text.text);
  EXPECT_EQ(t["code"][0].get<std::int32_t>(), text.code);

  EXPECT_EQ(out["undecoded"], json({{"MBC_STATE", 1}}));
}

TEST_F(PythonLog, ChannelFilterAndAFileThatIsNoLog) {
  mbc::testing::Filler fill(3);
  {
    mbc::testing::LogWriter w(log_);
    mbc::lcmt_robot_state s{};
    mbc::lcmt_joint_command c{};
    fill.Fill(s);
    fill.Fill(c);
    w.Write("MBC_STATE", 1, s);
    w.Write("MBC_COMMAND", 2, c);
  }
  const auto only = mbc::testing::RunCommand(Quote(MBC_VENV_PYTHON) + " " + Quote(MBC_LOG_SCRIPT) +
                                             " --types " + Quote(MBC_PYTHON_TYPES_DIR) +
                                             " --channel MBC_COMMAND " + Quote(log_));
  EXPECT_EQ(only.status, 0) << only.output;
  EXPECT_NE(only.output.find("MBC_COMMAND"), std::string::npos) << only.output;
  EXPECT_EQ(only.output.find("MBC_STATE"), std::string::npos) << only.output;

  const auto not_log =
      mbc::testing::RunCommand(Quote(MBC_VENV_PYTHON) + " " + Quote(MBC_LOG_SCRIPT) + " --types " +
                               Quote(MBC_PYTHON_TYPES_DIR) + " " + Quote(MBC_LOG_SCRIPT));
  EXPECT_EQ(not_log.status, 2) << not_log.output;
  EXPECT_NE(not_log.output.find("mbc_log.py"), std::string::npos) << not_log.output;
}

}  // namespace
