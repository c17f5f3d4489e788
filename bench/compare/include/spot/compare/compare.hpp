// `spotsim compare`: methods flown on the same worlds, compared trial by trial (results/SCHEMA.md
// "compare"). A trial of method A and the trial of method B with the same (cell, obstacle count,
// trial index) flew the same world (the trial seed depends on neither the method nor the build), so
// the pair is the unit: success by the exact McNemar test on the discordant pairs with Newcombe's
// interval of the difference, path length / flight time / replans / backups over the pairs where
// both succeed by the exact signed-rank test with the median difference and its order-statistic
// interval, Holm's adjustment over every comparison shown.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "spot/bench/trial.hpp"
#include "spot/campaign/meta.hpp"
#include "spot/campaign/stats.hpp"
#include "spot/compare/paired_stats.hpp"

namespace spot::compare {

// One result folder: its rows and what its meta.json says.
struct CampaignData {
  std::string dir;    // as given
  std::string label;  // its name in method labels and --as: the folder's base name (the path when two clash)
  std::vector<bench::TrialRecord> rows;
  bool has_meta = false;
  campaign::DecisiveConfig config;  // from meta.json (empty without one)
  std::string config_hash, revision;
};

// One side of a comparison: a method of a campaign, under its label.
struct Arm {
  std::string label;
  std::size_t campaign = 0;
  std::string method;
};

// A paired difference A - B over the trials both succeed.
struct MetricComparison {
  std::string name;  // path_length_m, flight_time_s, replans, backups
  int n = 0;         // pairs where both succeed
  MedianInterval median;
  SignedRankResult test;
  double p_holm = 1.0;
};

struct OutcomeTransition {
  std::string from, to;  // outcome of A, of B ("collision:dynamic" for a collision)
  int count = 0;
};

// A paired trial whose outcomes differ.
struct DiscordantTrial {
  int trial = 0;
  std::uint64_t seed = 0;
  std::string outcome_a, outcome_b;
};

// A against B in one cell and obstacle count.
struct Comparison {
  std::string cell;
  int obstacles = 0;
  std::string a, b;  // arm labels
  int n = 0;         // paired trials
  int success_a = 0, success_b = 0;
  int both = 0, only_a = 0, only_b = 0, neither = 0;  // only_a = b, only_b = c of McNemar
  double difference = 0.0;                            // success rate A - B
  campaign::Interval difference_ci;                   // Newcombe's method 10, 95 %
  double p = 1.0, p_holm = 1.0;                       // exact McNemar, Holm over every row shown
  std::vector<MetricComparison> metrics;
  std::vector<OutcomeTransition> transitions;
  std::vector<DiscordantTrial> discordant;
};

struct CompareResult {
  std::vector<CampaignData> campaigns;  // rows cleared
  std::vector<Arm> arms;
  std::vector<Comparison> comparisons;
};

struct CompareRequest {
  std::vector<std::string> dirs;     // one: methods of one campaign; several: across campaigns
  std::vector<std::string> methods;  // labels to compare (empty: all)
  std::string reference;             // label every other is compared with (empty: see Compare)
  // Methods a default reference is chosen from, in order of preference (spotsim passes the
  // registry's paper methods); the first arm whose method is listed, else the first arm.
  std::vector<std::string> preferred_references;
  std::string as;                    // "CAMPAIGN:method=label,..." (CAMPAIGN: label or dir as given)
};

// Read the folders and compare. The reference is --reference, else the first of --methods, else
// `spot` of the first campaign, else the first method of the first campaign in the paper's order;
// it is compared with every other selected arm. Across campaigns without --methods and --reference,
// each method of the first campaign is compared with the same method of every later one instead
// (one method, two builds or settings), when they share one. Across campaigns, every folder needs a meta.json
// and their worlds (scenario and seed, campaign::DecisiveConfig::world) must be the same; paired
// rows must carry the same seed. Returns 0, or 2 (bad input: *error says what) or 1 (internal).
int Compare(const CompareRequest& request, CompareResult* out, std::string* error);

// The same comparisons from rows already read (one campaign, arms = its methods), for `report`.
CompareResult CompareMethods(const std::vector<bench::TrialRecord>& rows, const std::string& reference);

enum class CompareFormat { kMarkdown, kCsv, kJson };
bool ParseCompareFormat(const std::string& s, CompareFormat* out);
struct Equivalence;  // equivalence.hpp
// With `equivalence` (md and json; csv has no place for it) its section is added: the Markdown
// table after the others, the JSON object under "equivalence".
std::string RenderCompare(const CompareResult& result, CompareFormat format, const Equivalence* equivalence = nullptr);

// A p-value as every compare table prints it: 4 decimals, or 1 significant digit below 1e-4.
std::string PValueText(double p);

// The statement of the methods, as printed with every output.
std::string MethodStatement();

}  // namespace spot::compare
