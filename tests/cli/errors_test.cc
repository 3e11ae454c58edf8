// Every error a user can meet, from tests/cli/errors.tsv (the one list that
// docs/ERRORS.md describes): the CLI exits with the listed code and its
// standard error names the place (file:line:col, field or option) and says
// the listed message; nothing is left in the output directory.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/cli/cli_runner.h"

namespace {

using mdle::cli_test::CliResult;
using mdle::cli_test::RunCli;
using mdle::cli_test::ScratchDir;

struct ErrorRow {
  std::string id, command, where, message;
  int exit_code = 0;
};

// gtest names a failing row by its id, not by its bytes.
void PrintTo(const ErrorRow& row, std::ostream* os) { *os << row.id << ": mdle " << row.command; }

std::string ErrorsTable() { return std::string(MDLE_CASES_DIR) + "/../tests/cli/errors.tsv"; }

std::vector<ErrorRow> LoadRows() {
  std::vector<ErrorRow> rows;
  std::ifstream in(ErrorsTable());
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cols;
    std::stringstream ss(line);
    std::string col;
    while (std::getline(ss, col, '\t')) cols.push_back(col);
    if (cols.size() != 5) {
      rows.push_back({"malformed_row_" + std::to_string(rows.size()), line, "", "", -1});
      continue;
    }
    rows.push_back({cols[0], cols[1], cols[3], cols[4], std::stoi(cols[2])});
  }
  return rows;
}

std::string Substitute(std::string word, const std::string& tmp) {
  const std::map<std::string, std::string> places = {
      {"{data}", MDLE_TEST_DATA_DIR}, {"{cases}", MDLE_CASES_DIR}, {"{tmp}", tmp}};
  for (const auto& [key, value] : places)
    for (std::size_t p; (p = word.find(key)) != std::string::npos;) word.replace(p, key.size(), value);
  return word;
}

std::vector<std::string> Words(const std::string& command, const std::string& tmp) {
  std::vector<std::string> words;
  std::stringstream ss(command);
  std::string w;
  while (ss >> w) words.push_back(Substitute(w, tmp));
  return words;
}

class ErrorsTest : public ::testing::TestWithParam<ErrorRow> {};

// Each row: exit code, the place named, the message, no file written.
TEST_P(ErrorsTest, ExitCodePlaceAndMessage) {
  const ErrorRow& row = GetParam();
  ASSERT_GE(row.exit_code, 0) << "malformed row in errors.tsv: " << row.command;
  ScratchDir tmp;
  const std::vector<std::string> args = Words(row.command, tmp.path().string());
  if (!args.empty() && args[0] != "frob" && !mdle::cli_test::HasCommand(args[0]))
    GTEST_SKIP() << "'mdle " << args[0] << "' is not built in";
  const CliResult r = RunCli(args, "", 120);
  EXPECT_EQ(r.exit_code, row.exit_code) << row.id << "\nstderr: " << r.err;
  EXPECT_NE(r.err.find(row.message), std::string::npos)
      << row.id << ": stderr lacks \"" << row.message << "\"\nstderr: " << r.err;
  if (row.where != "-")
    EXPECT_NE(r.err.find(row.where), std::string::npos)
        << row.id << ": stderr does not name \"" << row.where << "\"\nstderr: " << r.err;
  // A failed command leaves no output, whole or partial (no temporary files either).
  EXPECT_TRUE(std::filesystem::is_empty(tmp.path())) << row.id << " left files in its output dir";
}

std::string RowName(const ::testing::TestParamInfo<ErrorRow>& info) {
  std::string name = info.param.id;
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(Table, ErrorsTest, ::testing::ValuesIn(LoadRows()), RowName);

// The table is not empty, its ids are unique, and docs/ERRORS.md lists every row.
TEST(ErrorsTable, EveryRowDocumented) {
  const std::vector<ErrorRow> rows = LoadRows();
  ASSERT_GE(rows.size(), 80u);
  std::ifstream in(std::string(MDLE_CASES_DIR) + "/../docs/ERRORS.md");
  ASSERT_TRUE(in.good()) << "docs/ERRORS.md is missing";
  const std::string doc(std::istreambuf_iterator<char>(in), {});
  std::map<std::string, int> seen;
  for (const auto& row : rows) {
    EXPECT_EQ(++seen[row.id], 1) << "duplicate id " << row.id;
    EXPECT_NE(doc.find("`" + row.id + "`"), std::string::npos) << row.id << " is not in docs/ERRORS.md";
    EXPECT_NE(doc.find(row.message), std::string::npos)
        << row.id << ": docs/ERRORS.md lacks its message \"" << row.message << "\"";
  }
}

}  // namespace
