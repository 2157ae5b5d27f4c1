// ExportCsv against the messages written into the log, decoded here with
// the generated classes.
#include "mbc/export/csv_export.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>

#include "log_test_util.h"
#include "message_fill.h"

namespace mbc::exporter {
namespace {

/// Splits one CSV line (quoted fields with doubled quotes).
std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cur += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

struct Csv {
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
};

Csv ReadCsv(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  Csv csv;
  std::string line;
  std::getline(in, line);
  csv.header = SplitCsv(line);
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = SplitCsv(line);
    EXPECT_EQ(cells.size(), csv.header.size());
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < cells.size() && i < csv.header.size(); ++i)
      row[csv.header[i]] = cells[i];
    csv.rows.push_back(row);
  }
  return csv;
}

double D(const std::string& s) { return std::strtod(s.c_str(), nullptr); }
long long I(const std::string& s) { return std::strtoll(s.c_str(), nullptr, 10); }

TEST(CsvExport, ValuesMatchTheLog) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("mbc_csv_" + std::to_string(getpid()));
  const std::string log = (dir / "in.lcm").string();
  fs::create_directories(dir);
  std::vector<lcmt_robot_state> states(50);
  std::vector<lcmt_controller_status> status(20);
  lcmt_text_status text{};
  mbc::testing::Filler fill(42);
  {
    mbc::testing::LogWriter w(log);
    const std::int64_t t0 = 1'700'000'000'000'000;
    for (std::size_t k = 0; k < states.size(); ++k) {
      fill.Fill(states[k]);
      w.Write("MBC_STATE", t0 + 1000 * static_cast<std::int64_t>(k), states[k]);
      if (k < status.size()) {
        fill.Fill(status[k]);
        w.Write("MBC_CONTROLLER_STATUS", t0 + 1000 * static_cast<std::int64_t>(k) + 500, status[k]);
      }
    }
    fill.Fill(text);
    text.text = "a \"quoted\", comma";
    w.Write("MBC_SIM_STATUS", t0 + 60000, text);
    const std::uint8_t garbage[12] = {9, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9};
    w.Raw("OTHER", t0 + 61000, garbage, sizeof(garbage));
    w.Raw("MBC_STATE", t0 + 62000, garbage, sizeof(garbage));
  }
  const CsvExportResult r = ExportCsv(log, (dir / "csv").string());
  ASSERT_EQ(r.channels.size(), 3u);
  EXPECT_EQ(r.unknown.at("OTHER"), 1);
  EXPECT_EQ(r.channels.at("MBC_STATE").rows, 50);
  EXPECT_EQ(r.channels.at("MBC_STATE").decode_errors, 1);

  const Csv st = ReadCsv(r.channels.at("MBC_STATE").path);
  ASSERT_EQ(st.rows.size(), states.size());
  EXPECT_EQ(st.header.front(), "log_time_s");
  EXPECT_EQ(st.header.size(), 1u + 3 + 19 + 18 + 2 + 1);  // ... foot_contact, crc32
  for (std::size_t k = 0; k < states.size(); ++k) {
    const auto& row = st.rows[k];
    EXPECT_NEAR(D(row.at("log_time_s")), 1e-3 * static_cast<double>(k), 1e-9);
    EXPECT_EQ(I(row.at("utime")), states[k].utime);
    EXPECT_EQ(I(row.at("seq")), states[k].seq);
    for (int i = 0; i < 19; ++i) EXPECT_EQ(D(row.at("q_" + std::to_string(i))), states[k].q[i]);
    for (int i = 0; i < 18; ++i) EXPECT_EQ(D(row.at("v_" + std::to_string(i))), states[k].v[i]);
    EXPECT_EQ(I(row.at("foot_contact_1")), states[k].foot_contact[1]);
  }
  const Csv cs = ReadCsv(r.channels.at("MBC_CONTROLLER_STATUS").path);
  ASSERT_EQ(cs.rows.size(), status.size());
  for (std::size_t k = 0; k < status.size(); ++k) {
    const auto& row = cs.rows[k];
    for (int f = 0; f < 2; ++f) {
      for (int i = 0; i < 3; ++i) {
        const std::string fi = std::to_string(f) + "_" + std::to_string(i);
        EXPECT_EQ(D(row.at("foot_force_" + fi)), status[k].foot_force[f][i]);
        EXPECT_EQ(D(row.at("foot_cop_" + fi)), status[k].foot_cop[f][i]);
      }
    }
    EXPECT_EQ(static_cast<float>(D(row.at("tick_compute_us"))), status[k].tick_compute_us);
    EXPECT_EQ(I(row.at("fault_flags")), status[k].fault_flags);
  }
  const Csv tx = ReadCsv(r.channels.at("MBC_SIM_STATUS").path);
  ASSERT_EQ(tx.rows.size(), 1u);
  EXPECT_EQ(tx.rows[0].at("text"), text.text);
  EXPECT_EQ(tx.rows[0].at("source"), text.source);
  EXPECT_NEAR(D(tx.rows[0].at("log_time_s")), 0.060, 1e-9);

  // A channel filter.
  const CsvExportResult only = ExportCsv(log, (dir / "only").string(), "MBC_S.*");
  EXPECT_EQ(only.channels.size(), 2u);
  EXPECT_EQ(only.channels.count("MBC_CONTROLLER_STATUS"), 0u);
  fs::remove_all(dir);
}

TEST(CsvExport, MissingLog) {
  EXPECT_THROW(ExportCsv("/nonexistent/x.lcm", "/tmp/mbc_never"), std::runtime_error);
}

}  // namespace
}  // namespace mbc::exporter
