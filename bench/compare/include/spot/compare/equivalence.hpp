// `spotsim compare --equivalence`: does build (or setting) B keep build A's verdicts on the same
// worlds? The rule of results/SCHEMA.md "compare": a row keeps its verdict when the exact McNemar
// test on success, and the signed-rank tests of path length and flight time over the pairs where
// both succeed, show no difference at the 5 % level after Holm's adjustment over the rows shown,
// and B's success rate lies inside A's Wilson 95 % interval. Raw p values are shown beside the
// adjusted ones, so a reader can apply the stricter per-row reading.
#pragma once

#include <nlohmann/json_fwd.hpp>

#include <string>
#include <vector>

#include "spot/campaign/stats.hpp"
#include "spot/compare/compare.hpp"

namespace spot::compare {

struct EquivalenceRow {
  const Comparison* comparison = nullptr;
  campaign::Interval wilson_a;  // A's success rate, Wilson 95 %
  double rate_a = 0.0, rate_b = 0.0;
  bool b_inside = true;          // B's rate within wilson_a (closed)
  double p_length = 1.0, p_length_holm = 1.0, p_time = 1.0, p_time_holm = 1.0;
  bool keeps = true;             // every test at or above alpha (Holm) and b_inside
};

struct Equivalence {
  double alpha = 0.05;
  std::vector<EquivalenceRow> rows;
  int kept = 0;  // rows that keep their verdict
};

Equivalence JudgeEquivalence(const CompareResult& result, double alpha = 0.05);

// The section RenderCompare adds to the Markdown output, and its JSON object.
std::string EquivalenceMarkdown(const Equivalence& e);
nlohmann::json EquivalenceJson(const Equivalence& e);

}  // namespace spot::compare
