// `spotsim export --sqlite`: every trials.csv row comes back from its database row, a second
// export (or a rerun of the campaign) adds nothing, and the paired join of two campaigns in the
// database counts what `spotsim compare` counts.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <stdlib.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "spot/campaign/csv.hpp"
#include "spot/cluster/process.hpp"

namespace spot::results_db {
namespace {

using cluster::CommandResult;

const std::string kPairs = SPOTSIM_PAIRS;
const std::string kSmoke = std::string(SPOT_SOURCE_DIR) + "/scenarios/smoke.yaml";

CommandResult Pairs(std::vector<std::string> args) {
  args.insert(args.begin(), kPairs);
  return cluster::RunCommand(args);
}

std::string ReadText(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every row of a query as text fields (NULL as "NULL").
std::vector<std::vector<std::string>> Query(const std::string& db_path, const std::string& sql,
                                            std::vector<std::string>* columns = nullptr) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  std::vector<std::vector<std::string>> rows;
  if (columns)
    for (int c = 0; c < sqlite3_column_count(st); ++c) columns->push_back(sqlite3_column_name(st, c));
  while (sqlite3_step(st) == SQLITE_ROW) {
    std::vector<std::string> row;
    for (int c = 0; c < sqlite3_column_count(st); ++c) {
      const unsigned char* t = sqlite3_column_text(st, c);
      row.push_back(t ? reinterpret_cast<const char*>(t) : "NULL");
    }
    rows.push_back(row);
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return rows;
}

int Count(const std::string& db, const std::string& table) {
  return std::stoi(Query(db, "SELECT COUNT(*) FROM " + table)[0][0]);
}

class Export : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (getenv("TMPDIR") ? std::string(getenv("TMPDIR")) : std::string("/tmp")) + "/spot-export.XXXXXX";
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    ASSERT_NE(::mkdtemp(buf.data()), nullptr);
    dir_ = buf.data();
  }
  void TearDown() override { cluster::RunCommand({"rm", "-rf", "--", dir_}); }
  void Run(const std::string& out, std::vector<std::string> flags) {
    std::vector<std::string> args = {"run", "--scenario", kSmoke, "--out", out, "--progress", "never", "--jobs", "2"};
    args.insert(args.end(), flags.begin(), flags.end());
    const CommandResult r = Pairs(args);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  std::string dir_;
};

TEST_F(Export, EveryTrialsCsvRowEqualsItsDatabaseRow) {
  const std::string a = dir_ + "/a", db = dir_ + "/results.sqlite";
  Run(a, {"--method", "base,alt", "--obstacles", "0,5", "--trials", "4"});
  const CommandResult r = Pairs({"export", a, "--sqlite", db});
  ASSERT_EQ(r.status, 0) << r.err;
  std::vector<std::string> columns;
  const auto rows = Query(db, "SELECT * FROM trials ORDER BY cell, method, obstacles, trial", &columns);
  // The table has every trials.csv column, in order, after campaign_id.
  std::vector<std::string> expected = {"campaign_id"};
  for (const std::string& c : campaign::TrialCsvColumns()) expected.push_back(c);
  ASSERT_EQ(columns, expected);
  std::vector<bench::TrialRecord> csv;
  std::string e;
  ASSERT_TRUE(campaign::ReadTrialsCsv(a + "/trials.csv", &csv, &e)) << e;
  campaign::SortCanonical(&csv);
  ASSERT_EQ(rows.size(), csv.size());
  ASSERT_EQ(rows.size(), 16u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    // The database row as a trials.csv line (its text fields quoted as the CSV quotes them).
    std::string line;
    for (std::size_t c = 1; c < rows[i].size(); ++c) {
      const bool quoted = columns[c] == "message" || columns[c] == "cell";  // as FormatTrialRow quotes them
      line += (c > 1 ? "," : "") + (quoted ? "\"" + rows[i][c] + "\"" : rows[i][c]);
    }
    bench::TrialRecord back;
    ASSERT_TRUE(campaign::ParseTrialRow(line, &back, &e)) << e << ": " << line;
    EXPECT_EQ(campaign::FormatTrialRow(back), campaign::FormatTrialRow(csv[i]));
  }
  const auto camp = Query(db, "SELECT config_hash, scenario, seed, trials, revision FROM campaigns");
  ASSERT_EQ(camp.size(), 1u);
  const nlohmann::json meta = nlohmann::json::parse(ReadText(a + "/meta.json"));
  EXPECT_EQ(camp[0][0], meta["config_hash"].get<std::string>());
  EXPECT_EQ(camp[0][1], "smoke");
  EXPECT_EQ(camp[0][2], "7");
  EXPECT_EQ(camp[0][3], "4");
  EXPECT_EQ(camp[0][4], meta["git_revision"].get<std::string>());
  EXPECT_EQ(Count(db, "methods"), 2);
  // The cells view counts the trials of each (cell, method, obstacles).
  for (const auto& c : Query(db, "SELECT n, successes + collisions + timeouts + errors + out_of_bounds FROM cells")) {
    EXPECT_EQ(c[0], "4");
    EXPECT_EQ(c[1], "4");
  }
}

TEST_F(Export, ASecondExportOrARerunAddsNothingAnotherCampaignAccumulates) {
  const std::string a = dir_ + "/a", rerun = dir_ + "/rerun", other = dir_ + "/other", db = dir_ + "/r.sqlite";
  const std::vector<std::string> flags = {"--method", "base", "--obstacles", "5", "--trials", "3"};
  Run(a, flags);
  Run(rerun, flags);
  std::vector<std::string> f = flags;
  f.insert(f.end(), {"--seed", "8"});
  Run(other, f);
  ASSERT_EQ(Pairs({"export", a, "--sqlite", db}).status, 0);
  const std::string first = ReadText(db);
  CommandResult r = Pairs({"export", a, rerun, "--sqlite", db});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("0 campaign(s) and 0 trial(s) added"), std::string::npos) << r.err;
  EXPECT_EQ(ReadText(db), first);  // untouched
  EXPECT_EQ(Count(db, "campaigns"), 1);
  EXPECT_EQ(Count(db, "trials"), 3);
  r = Pairs({"export", other, "--sqlite", db});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(Count(db, "campaigns"), 2);
  EXPECT_EQ(Count(db, "trials"), 6);
  // Bad input: nothing written.
  ASSERT_EQ(cluster::RunCommand({"mkdir", dir_ + "/bare"}).status, 0);
  ASSERT_EQ(cluster::RunCommand({"cp", a + "/trials.csv", dir_ + "/bare/"}).status, 0);
  const std::string before = ReadText(db);
  r = Pairs({"export", a, dir_ + "/bare", "--sqlite", db});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("meta.json"), std::string::npos) << r.err;
  EXPECT_EQ(ReadText(db), before);
  std::ofstream(dir_ + "/not.sqlite") << "hello\n";
  r = Pairs({"export", a, "--sqlite", dir_ + "/not.sqlite"});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(ReadText(dir_ + "/not.sqlite"), "hello\n");
  r = Pairs({"export", dir_ + "/bare", "--sqlite", dir_ + "/new.sqlite"});
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(ReadText(dir_ + "/new.sqlite").empty());
}

// The README's paired join: per obstacle count, the trials only X succeeds (b) and only Y (c).
const char* const kPairedJoin = R"SQL(
SELECT x.cell, x.obstacles, COUNT(*) AS n,
       SUM(x.outcome = 'success' AND y.outcome <> 'success') AS only_x,
       SUM(x.outcome <> 'success' AND y.outcome = 'success') AS only_y
FROM trials x JOIN trials y
  ON x.cell = y.cell AND x.obstacles = y.obstacles AND x.trial = y.trial AND x.seed = y.seed
WHERE x.campaign_id = 1 AND x.method = 'base' AND y.campaign_id = 2 AND y.method = 'alt'
GROUP BY x.cell, x.obstacles ORDER BY x.cell, x.obstacles)SQL";

TEST_F(Export, PairedJoinOfTwoCampaignsCountsWhatCompareCounts) {
  const std::string x = dir_ + "/x", y = dir_ + "/y", db = dir_ + "/r.sqlite";
  Run(x, {"--method", "base", "--obstacles", "5,10", "--trials", "15"});
  Run(y, {"--method", "alt", "--obstacles", "5,10", "--trials", "15"});
  ASSERT_EQ(Pairs({"export", x, y, "--sqlite", db}).status, 0);
  const auto joined = Query(db, kPairedJoin);
  const CommandResult c = Pairs({"compare", x, y, "--reference", "base", "--format", "json"});
  ASSERT_EQ(c.status, 0) << c.err;
  const nlohmann::json j = nlohmann::json::parse(c.out);
  ASSERT_EQ(joined.size(), j["comparisons"].size());
  ASSERT_EQ(joined.size(), 2u);
  int discordant = 0;
  for (std::size_t i = 0; i < joined.size(); ++i) {
    const nlohmann::json& k = j["comparisons"][i];
    EXPECT_EQ(std::stoi(joined[i][1]), k["obstacles"].get<int>());
    EXPECT_EQ(std::stoi(joined[i][2]), k["n"].get<int>());
    EXPECT_EQ(std::stoi(joined[i][3]), k["a_only"].get<int>());
    EXPECT_EQ(std::stoi(joined[i][4]), k["b_only"].get<int>());
    discordant += std::stoi(joined[i][3]) + std::stoi(joined[i][4]);
  }
  EXPECT_GT(discordant, 0);
}

}  // namespace
}  // namespace spot::results_db
