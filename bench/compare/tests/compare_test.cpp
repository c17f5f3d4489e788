// `spotsim compare` end to end: a hand-made pair of campaigns whose discordant pairs are known,
// refusal of campaigns that did not fly the same worlds, and the same result from a campaign run
// whole and from its merged shards.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "spot/campaign/csv.hpp"
#include "spot/cluster/process.hpp"
#include "spot/compare/paired_stats.hpp"

namespace spot::compare {
namespace {

using cluster::CommandResult;
using json = nlohmann::json;

const std::string kPairs = SPOTSIM_PAIRS;
const std::string kSmoke = std::string(SPOT_SOURCE_DIR) + "/scenarios/smoke.yaml";

CommandResult Pairs(std::vector<std::string> args) {
  args.insert(args.begin(), kPairs);
  return cluster::RunCommand(args);
}

class Compare : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (getenv("TMPDIR") ? std::string(getenv("TMPDIR")) : std::string("/tmp")) + "/spot-compare.XXXXXX";
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    ASSERT_NE(::mkdtemp(buf.data()), nullptr);
    dir_ = buf.data();
  }
  void TearDown() override { cluster::RunCommand({"rm", "-rf", "--", dir_}); }

  void Run(const std::string& out, std::vector<std::string> flags, const std::string& scenario = kSmoke) {
    std::vector<std::string> args = {"run", "--scenario", scenario, "--out", out, "--progress", "never", "--jobs", "2"};
    args.insert(args.end(), flags.begin(), flags.end());
    const CommandResult r = Pairs(args);
    ASSERT_EQ(r.status, 0) << r.err;
  }

  std::string dir_;
};

// Rewrite a campaign's rows: outcome by trial (absent: success) and path length 10 + trial + extra.
void Rewrite(const std::string& dir, const std::map<int, bench::Outcome>& failures, const std::map<int, double>& extra) {
  std::vector<bench::TrialRecord> rows;
  std::string e;
  ASSERT_TRUE(campaign::ReadTrialsCsv(dir + "/trials.csv", &rows, &e)) << e;
  for (bench::TrialRecord& r : rows) {
    const auto f = failures.find(r.trial);
    r.outcome = f == failures.end() ? bench::Outcome::kSuccess : f->second;
    r.collision_with = r.outcome == bench::Outcome::kCollision ? bench::CollisionWith::kDynamic : bench::CollisionWith::kNone;
    const auto x = extra.find(r.trial);
    r.path_length_m = 10.0 + r.trial + (x == extra.end() ? 0.0 : x->second);
  }
  ASSERT_TRUE(campaign::WriteTrialsCsvAtomic(dir + "/trials.csv", rows, &e)) << e;
}

TEST_F(Compare, HandMadeCampaignsGiveTheirKnownDiscordantPairsAndTransitions) {
  const std::string a = dir_ + "/A", b = dir_ + "/B";
  Run(a, {"--method", "base", "--obstacles", "5", "--trials", "10"});
  ASSERT_EQ(cluster::RunCommand({"cp", "-r", a, b}).status, 0);
  using O = bench::Outcome;
  // A fails trials 1 (collision), 4, 7 (timeout); B fails 2, 3, 4, 8, 9 (out of bounds).
  Rewrite(a, {{1, O::kCollision}, {4, O::kTimeout}, {7, O::kTimeout}}, {});
  Rewrite(b, {{2, O::kOutOfBounds}, {3, O::kOutOfBounds}, {4, O::kOutOfBounds}, {8, O::kOutOfBounds}, {9, O::kOutOfBounds}},
          {{0, -0.3}, {5, -0.1}, {6, -0.2}});  // both succeed on 0, 5, 6: A - B = 0.3, 0.1, 0.2
  const CommandResult r = Pairs({"compare", a, b, "--as", "A:base=old,B:base=new", "--format", "json"});
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j["comparisons"].size(), 1u);
  const json& c = j["comparisons"][0];
  EXPECT_EQ(c["a"], "old");
  EXPECT_EQ(c["b"], "new");
  EXPECT_EQ(c["n"], 10);
  EXPECT_EQ(c["success_a"], 7);
  EXPECT_EQ(c["success_b"], 5);
  EXPECT_EQ(c["a_only"], 4);  // 2, 3, 8, 9
  EXPECT_EQ(c["b_only"], 2);  // 1, 7
  EXPECT_EQ(c["neither"], 1);  // 4
  EXPECT_EQ(c["both"], 3);
  EXPECT_NEAR(c["p_mcnemar"].get<double>(), 44.0 / 64.0, 1e-12);  // 2 P(X <= 2), X ~ B(6, 1/2)
  EXPECT_NEAR(c["difference"].get<double>(), 0.2, 1e-12);
  std::map<std::string, int> transitions;
  for (const json& t : c["transitions"]) transitions[t["a"].get<std::string>() + ">" + t["b"].get<std::string>()] = t["count"];
  const std::map<std::string, int> expected = {{"success>out_of_bounds", 4},
                                               {"collision:dynamic>success", 1},
                                               {"timeout>success", 1},
                                               {"timeout>out_of_bounds", 1}};
  EXPECT_EQ(transitions, expected);
  std::set<int> discordant;
  for (const json& d : c["discordant"]) discordant.insert(d["trial"].get<int>());
  EXPECT_EQ(discordant, (std::set<int>{1, 2, 3, 4, 7, 8, 9}));
  const json& length = c["metrics"]["path_length_m"];
  EXPECT_EQ(length["n"], 3);
  EXPECT_NEAR(length["median"].get<double>(), 0.2, 1e-9);
  EXPECT_NEAR(length["ci"][0].get<double>(), 0.1, 1e-9);  // 3 pairs: [min, max], below 95 %
  EXPECT_NEAR(length["ci"][1].get<double>(), 0.3, 1e-9);
  EXPECT_NEAR(length["p"].get<double>(), 0.25, 1e-12);  // all 3 positive: 2 of 8 sign patterns
  // Without --as the clashing names get their campaign; md says which tests it used.
  const CommandResult md = Pairs({"compare", a, b});
  ASSERT_EQ(md.status, 0) << md.err;
  EXPECT_NE(md.out.find("| A:base | B:base | 10 | 7 | 5 | 4 | 2 |"), std::string::npos) << md.out;
  EXPECT_NE(md.out.find("McNemar"), std::string::npos);
  EXPECT_NE(md.out.find("Holm"), std::string::npos);
  EXPECT_NE(md.out.find("Newcombe"), std::string::npos);
}

// --equivalence: a copy keeps every verdict; a shift of every length (7 of 7 pairs, signed-rank
// p = 2/128) changes it by the length test; a fall from 7 to 2 successes changes it by A's Wilson
// interval alone (McNemar b = 5, c = 0: p = 1/16, not below 5 %).
TEST_F(Compare, EquivalenceKeepsACopyAndNamesWhatChangedAVerdict) {
  const std::string a = dir_ + "/A", same = dir_ + "/same", longer = dir_ + "/longer", worse = dir_ + "/worse";
  Run(a, {"--method", "base", "--obstacles", "5", "--trials", "10"});
  for (const std::string& d : {same, longer, worse}) ASSERT_EQ(cluster::RunCommand({"cp", "-r", a, d}).status, 0);
  using O = bench::Outcome;
  const std::map<int, O> a_fail = {{1, O::kCollision}, {4, O::kTimeout}, {7, O::kTimeout}};
  Rewrite(a, a_fail, {});
  Rewrite(same, a_fail, {});
  std::map<int, double> plus_one;
  for (int t = 0; t < 10; ++t) plus_one[t] = 1.0;
  Rewrite(longer, a_fail, plus_one);
  std::map<int, O> worse_fail = a_fail;
  for (int t : {0, 2, 3, 5, 6}) worse_fail[t] = O::kTimeout;  // successes left: 8, 9
  Rewrite(worse, worse_fail, {});
  const CommandResult r = Pairs({"compare", a, same, longer, worse, "--equivalence", "--format", "json"});
  ASSERT_EQ(r.status, 0) << r.err;
  const json e = json::parse(r.out)["equivalence"];
  ASSERT_EQ(e["rows"].size(), 3u);
  // Wilson 95 % of 7/10 from its closed form.
  const double z = 1.959963984540054, n = 10.0, ph = 0.7;
  const double centre = (ph + z * z / (2 * n)) / (1 + z * z / n);
  const double half = z / (1 + z * z / n) * std::sqrt(ph * (1 - ph) / n + z * z / (4 * n * n));
  std::map<std::string, json> by_b;
  for (const json& row : e["rows"]) by_b[row["b"].get<std::string>()] = row;
  for (const auto& [b, row] : by_b) {
    EXPECT_NEAR(row["wilson_a"][0].get<double>(), centre - half, 1e-12) << b;
    EXPECT_NEAR(row["wilson_a"][1].get<double>(), centre + half, 1e-12) << b;
  }
  const json& s = by_b.at("same:base");
  EXPECT_TRUE(s["keeps"].get<bool>());
  EXPECT_TRUE(s["b_inside"].get<bool>());
  const json& l = by_b.at("longer:base");
  EXPECT_FALSE(l["keeps"].get<bool>());
  EXPECT_TRUE(l["b_inside"].get<bool>());
  EXPECT_NEAR(l["p_length"].get<double>(), 2.0 / 128.0, 1e-12);
  EXPECT_EQ(l["p_success"].get<double>(), 1.0);
  const json& w = by_b.at("worse:base");
  EXPECT_FALSE(w["keeps"].get<bool>());
  EXPECT_FALSE(w["b_inside"].get<bool>());
  EXPECT_NEAR(w["p_success"].get<double>(), 1.0 / 16.0, 1e-12);
  EXPECT_EQ(e["kept"], 1);
  const CommandResult md = Pairs({"compare", a, same, "--equivalence"});
  ASSERT_EQ(md.status, 0) << md.err;
  EXPECT_NE(md.out.find("1 of 1 rows keep their verdict: no verdict changed."), std::string::npos) << md.out;
  EXPECT_EQ(Pairs({"compare", a, same, "--equivalence", "--format", "csv"}).status, 2);
}

TEST_F(Compare, RefusesCampaignsThatDidNotFlyTheSameWorlds) {
  const std::string a = dir_ + "/a", seed = dir_ + "/seed", other = dir_ + "/other", bare = dir_ + "/bare";
  Run(a, {"--method", "base", "--obstacles", "5", "--trials", "2"});
  Run(seed, {"--method", "base", "--obstacles", "5", "--trials", "2", "--seed", "99"});
  // The same scenario name (so the same trial seeds) with another time limit: other worlds to fly.
  ASSERT_EQ(cluster::RunCommand({"sh", "-c", "sed 's/^time_limit_s: 25/time_limit_s: 30/' '" + kSmoke + "' > '" + dir_ +
                                               "/longer.yaml'"}).status, 0);
  Run(other, {"--method", "base", "--obstacles", "5", "--trials", "2"}, dir_ + "/longer.yaml");
  CommandResult r = Pairs({"compare", a, seed});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("campaign.seed"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  r = Pairs({"compare", a, other});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("scenario.time_limit_s"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("campaign.seed"), std::string::npos) << r.err;
  ASSERT_EQ(cluster::RunCommand({"mkdir", bare}).status, 0);
  ASSERT_EQ(cluster::RunCommand({"cp", a + "/trials.csv", bare + "/"}).status, 0);
  r = Pairs({"compare", a, bare});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("meta.json"), std::string::npos) << r.err;
  r = Pairs({"compare", a, "--methods", "base,nosuch"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("nosuch"), std::string::npos) << r.err;
  r = Pairs({"compare", a, "--as", "zz:base=x"});
  EXPECT_EQ(r.status, 2);
}

TEST_F(Compare, WholeCampaignAndItsMergedShardsGiveTheSameComparison) {
  const std::string whole = dir_ + "/whole", merged = dir_ + "/merged";
  const std::vector<std::string> flags = {"--method", "base,alt", "--obstacles", "5,10", "--trials", "12"};
  Run(whole, flags);
  for (int i = 0; i < 3; ++i) {
    std::vector<std::string> f = flags;
    f.insert(f.end(), {"--shard", std::to_string(i) + "/3"});
    Run(dir_ + "/s" + std::to_string(i), f);
  }
  const CommandResult m = Pairs({"merge", dir_ + "/s0", dir_ + "/s1", dir_ + "/s2", "--out", merged});
  ASSERT_EQ(m.status, 0) << m.err;
  const CommandResult x = Pairs({"compare", whole, "--reference", "base", "--format", "csv"});
  const CommandResult y = Pairs({"compare", merged, "--reference", "base", "--format", "csv"});
  ASSERT_EQ(x.status, 0) << x.err;
  ASSERT_EQ(y.status, 0) << y.err;
  EXPECT_EQ(x.out, y.out);
  // Across the two (the same worlds): each method against itself, no pair differs in anything.
  const CommandResult across = Pairs({"compare", whole, merged, "--format", "json"});
  ASSERT_EQ(across.status, 0) << across.err;
  const json same = json::parse(across.out);
  ASSERT_EQ(same["comparisons"].size(), 4u);  // base and alt at 5 and 10 obstacles
  for (const json& c : same["comparisons"]) {
    EXPECT_EQ(c["a"].get<std::string>().substr(c["a"].get<std::string>().find(':')),
              c["b"].get<std::string>().substr(c["b"].get<std::string>().find(':')));
    EXPECT_EQ(c["n"], 12);
    EXPECT_EQ(c["a_only"], 0);
    EXPECT_EQ(c["b_only"], 0);
    EXPECT_EQ(c["p_mcnemar"], 1.0);
    EXPECT_EQ(c["metrics"]["path_length_m"]["n_nonzero"], 0);
  }
  // Not a vacuous equality: the counts equal a direct count over the rows, with discordant pairs.
  std::vector<bench::TrialRecord> rows;
  std::string e;
  ASSERT_TRUE(campaign::ReadTrialsCsv(whole + "/trials.csv", &rows, &e)) << e;
  std::map<std::pair<int, int>, std::map<std::string, bool>> ok;  // (obstacles, trial) -> method -> success
  for (const bench::TrialRecord& r : rows) ok[{r.obstacles, r.trial}][r.method] = r.outcome == bench::Outcome::kSuccess;
  std::map<int, std::pair<int, int>> bc;
  for (const auto& [key, by] : ok) {
    if (by.at("base") && !by.at("alt")) ++bc[key.first].first;
    if (!by.at("base") && by.at("alt")) ++bc[key.first].second;
  }
  const json j = json::parse(Pairs({"compare", whole, "--methods", "base,alt", "--format", "json"}).out);
  ASSERT_EQ(j["comparisons"].size(), 2u);
  int discordant = 0;
  for (const json& c : j["comparisons"]) {
    const int obstacles = c["obstacles"];
    EXPECT_EQ(c["a_only"], bc[obstacles].first);
    EXPECT_EQ(c["b_only"], bc[obstacles].second);
    EXPECT_NEAR(c["p_mcnemar"].get<double>(), McNemarExactP(bc[obstacles].first, bc[obstacles].second), 1e-12);
    discordant += bc[obstacles].first + bc[obstacles].second;
  }
  EXPECT_GT(discordant, 0);
}

}  // namespace
}  // namespace spot::compare
