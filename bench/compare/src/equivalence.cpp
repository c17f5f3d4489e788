// The equivalence verdict over comparisons already computed (the tests are those of compare.cpp;
// only A's Wilson interval is new here).
#include "spot/compare/equivalence.hpp"

#include <nlohmann/json.hpp>

#include <sstream>

#include "spot/bench/number_text.hpp"

namespace spot::compare {

namespace {

const MetricComparison* FindMetric(const Comparison& c, const std::string& name) {
  for (const MetricComparison& m : c.metrics)
    if (m.name == name) return &m;
  return nullptr;
}

std::string Pct(double v) { return bench::FixedText(100.0 * v, 1); }

}  // namespace

Equivalence JudgeEquivalence(const CompareResult& result, double alpha) {
  Equivalence e;
  e.alpha = alpha;
  for (const Comparison& c : result.comparisons) {
    EquivalenceRow row;
    row.comparison = &c;
    row.wilson_a = campaign::WilsonInterval(c.success_a, c.n);
    row.rate_a = c.n > 0 ? static_cast<double>(c.success_a) / c.n : 0.0;
    row.rate_b = c.n > 0 ? static_cast<double>(c.success_b) / c.n : 0.0;
    // Closed interval, with a tolerance far below one trial, so a rate equal to an end is inside.
    row.b_inside = c.n == 0 || (row.rate_b >= row.wilson_a.lo - 1e-9 && row.rate_b <= row.wilson_a.hi + 1e-9);
    if (const MetricComparison* m = FindMetric(c, "path_length_m")) {
      row.p_length = m->test.n_nonzero == 0 ? 1.0 : m->test.p;
      row.p_length_holm = m->test.n_nonzero == 0 ? 1.0 : m->p_holm;
    }
    if (const MetricComparison* m = FindMetric(c, "flight_time_s")) {
      row.p_time = m->test.n_nonzero == 0 ? 1.0 : m->test.p;
      row.p_time_holm = m->test.n_nonzero == 0 ? 1.0 : m->p_holm;
    }
    row.keeps = row.b_inside && c.p_holm >= alpha && row.p_length_holm >= alpha && row.p_time_holm >= alpha;
    e.kept += row.keeps ? 1 : 0;
    e.rows.push_back(row);
  }
  return e;
}

std::string EquivalenceMarkdown(const Equivalence& e) {
  std::ostringstream o;
  o << "\n## Equivalence: does B keep A's verdict?\n\n"
    << "A row keeps its verdict when the exact McNemar test (success) and the signed-rank tests of path "
       "length and flight time (pairs where both succeed) show no difference at the "
    << bench::FixedText(100.0 * e.alpha, 0)
    << " % level after Holm's adjustment, and B's success rate lies inside A's Wilson 95 % interval. "
       "Raw p in brackets.\n\n";
  o << "| cell | obstacles | A | B | n | A rate [Wilson 95%] | B rate | B inside | p success | p length | p time | verdict |\n";
  o << "|---|---:|---|---|---:|---|---:|---|---|---|---|---|\n";
  for (const EquivalenceRow& r : e.rows) {
    const Comparison& c = *r.comparison;
    o << "| " << (c.cell.empty() ? "-" : c.cell) << " | " << c.obstacles << " | " << c.a << " | " << c.b << " | " << c.n
      << " | " << Pct(r.rate_a) << " % [" << Pct(r.wilson_a.lo) << ", " << Pct(r.wilson_a.hi) << "] | " << Pct(r.rate_b)
      << " % | " << (r.b_inside ? "yes" : "no") << " | " << PValueText(c.p_holm) << " (" << PValueText(c.p) << ") | " << PValueText(r.p_length_holm)
      << " (" << PValueText(r.p_length) << ") | " << PValueText(r.p_time_holm) << " (" << PValueText(r.p_time) << ") | "
      << (r.keeps ? "kept" : "changed") << " |\n";
  }
  o << "\n" << e.kept << " of " << e.rows.size() << " rows keep their verdict"
    << (e.kept == static_cast<int>(e.rows.size()) ? ": no verdict changed.\n" : ".\n");
  return o.str();
}

nlohmann::json EquivalenceJson(const Equivalence& e) {
  nlohmann::json j;
  j["alpha"] = e.alpha;
  j["kept"] = e.kept;
  j["rows"] = nlohmann::json::array();
  for (const EquivalenceRow& r : e.rows) {
    const Comparison& c = *r.comparison;
    j["rows"].push_back({{"cell", c.cell},
                         {"obstacles", c.obstacles},
                         {"a", c.a},
                         {"b", c.b},
                         {"n", c.n},
                         {"rate_a", r.rate_a},
                         {"wilson_a", {r.wilson_a.lo, r.wilson_a.hi}},
                         {"rate_b", r.rate_b},
                         {"b_inside", r.b_inside},
                         {"p_success", c.p},
                         {"p_success_holm", c.p_holm},
                         {"p_length", r.p_length},
                         {"p_length_holm", r.p_length_holm},
                         {"p_time", r.p_time},
                         {"p_time_holm", r.p_time_holm},
                         {"keeps", r.keeps}});
  }
  return j;
}

}  // namespace spot::compare
