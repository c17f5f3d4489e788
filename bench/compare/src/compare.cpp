// Pairing, the per-cell comparisons and their three renderings. Pairs are matched by (cell,
// obstacles, trial), never by row order, so a campaign and its merged shards give the same pairs.
#include "spot/compare/compare.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "spot/bench/number_text.hpp"
#include "spot/campaign/meta.hpp"
#include "spot/campaign/csv.hpp"
#include "spot/campaign/tables.hpp"
#include "spot/compare/equivalence.hpp"

namespace spot::compare {

using bench::Outcome;
using bench::TrialRecord;
using json = nlohmann::json;

namespace {

using PairKey = std::tuple<std::string, int, int>;  // cell, obstacles, trial

std::string OutcomeName(const TrialRecord& r) {
  std::string s = bench::to_string(r.outcome);
  if (r.outcome == Outcome::kCollision) s += std::string(":") + bench::to_string(r.collision_with);
  return s;
}

// Paired differences of a column are taken on the 1e-6 grid trials.csv prints, so that equal
// printed values give an exact 0 and equal gaps tie exactly.
double GridDifference(double a, double b) { return std::round((a - b) * 1e6) / 1e6; }

std::string BaseName(const std::string& dir) {
  std::string d = dir;
  while (d.size() > 1 && d.back() == '/') d.pop_back();
  const std::size_t slash = d.rfind('/');
  return slash == std::string::npos ? d : d.substr(slash + 1);
}

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : s) {
    if (ch == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  out.push_back(cur);
  return out;
}

// Cells in the order of their first row.
std::vector<std::string> CellOrder(const std::vector<const std::vector<TrialRecord>*>& sets) {
  std::vector<std::string> cells;
  for (const auto* rows : sets)
    for (const TrialRecord& r : *rows)
      if (std::find(cells.begin(), cells.end(), r.cell) == cells.end()) cells.push_back(r.cell);
  return cells;
}

struct ArmRows {
  std::map<PairKey, const TrialRecord*> by_key;
};

ArmRows RowsOf(const std::vector<TrialRecord>& rows, const std::string& method) {
  ArmRows a;
  for (const TrialRecord& r : rows)
    if (r.method == method) a.by_key[{r.cell, r.obstacles, r.trial}] = &r;
  return a;
}

struct MetricColumn {
  const char* name;
  double (*get)(const TrialRecord&);
};
const std::vector<MetricColumn>& Metrics() {
  static const std::vector<MetricColumn> kMetrics = {
      {"path_length_m", [](const TrialRecord& r) { return r.path_length_m; }},
      {"flight_time_s", [](const TrialRecord& r) { return r.flight_time_s; }},
      {"replans", [](const TrialRecord& r) { return static_cast<double>(r.replans); }},
      {"backups", [](const TrialRecord& r) { return static_cast<double>(r.backups); }},
  };
  return kMetrics;
}

// A against B over every (cell, obstacles) both have; seeds checked when `seed_error` is given.
std::vector<Comparison> CompareArms(const Arm& a, const ArmRows& ra, const Arm& b, const ArmRows& rb,
                                    const std::vector<std::string>& cells, std::string* seed_error) {
  std::map<std::pair<std::string, int>, std::vector<std::pair<const TrialRecord*, const TrialRecord*>>> groups;
  for (const auto& [key, row_a] : ra.by_key) {
    const auto it = rb.by_key.find(key);
    if (it == rb.by_key.end()) continue;
    if (seed_error && row_a->seed != it->second->seed && seed_error->empty())
      *seed_error = "trial " + campaign::TrialKeyString(a.method, std::get<1>(key), std::get<2>(key), std::get<0>(key)) +
                    " has seed " + std::to_string(row_a->seed) + " in " + a.label + " and " +
                    std::to_string(it->second->seed) + " in " + b.label + " (not the same world)";
    groups[{std::get<0>(key), std::get<1>(key)}].push_back({row_a, it->second});
  }
  std::vector<Comparison> out;
  for (const std::string& cell : cells) {
    for (auto& [gk, pairs] : groups) {
      if (gk.first != cell) continue;
      Comparison c;
      c.cell = cell;
      c.obstacles = gk.second;
      c.a = a.label;
      c.b = b.label;
      c.n = static_cast<int>(pairs.size());
      std::vector<std::vector<double>> diffs(Metrics().size());
      std::map<std::pair<std::string, std::string>, int> transitions;
      for (const auto& [x, y] : pairs) {  // in trial order (map order)
        const bool sx = x->outcome == Outcome::kSuccess, sy = y->outcome == Outcome::kSuccess;
        c.success_a += sx;
        c.success_b += sy;
        if (sx && sy) {
          ++c.both;
          for (std::size_t m = 0; m < Metrics().size(); ++m)
            diffs[m].push_back(GridDifference(Metrics()[m].get(*x), Metrics()[m].get(*y)));
        } else if (sx) {
          ++c.only_a;
        } else if (sy) {
          ++c.only_b;
        } else {
          ++c.neither;
        }
        const std::string ox = OutcomeName(*x), oy = OutcomeName(*y);
        if (ox != oy) {
          ++transitions[{ox, oy}];
          c.discordant.push_back({x->trial, x->seed, ox, oy});
        }
      }
      c.difference = c.n > 0 ? static_cast<double>(c.only_a - c.only_b) / c.n : 0.0;
      c.difference_ci = NewcombePairedDifference(c.both, c.only_a, c.only_b, c.neither);
      c.p = McNemarExactP(c.only_a, c.only_b);
      for (std::size_t m = 0; m < Metrics().size(); ++m) {
        MetricComparison mc;
        mc.name = Metrics()[m].name;
        mc.n = static_cast<int>(diffs[m].size());
        mc.median = MedianWithInterval(diffs[m]);
        mc.test = WilcoxonSignedRankExact(diffs[m]);
        c.metrics.push_back(mc);
      }
      for (const auto& [k, count] : transitions) c.transitions.push_back({k.first, k.second, count});
      out.push_back(std::move(c));
    }
  }
  return out;
}

// Holm over the success tests of every row, and separately over each metric's tests.
void AdjustAll(std::vector<Comparison>* rows) {
  std::vector<double> p;
  for (const Comparison& c : *rows) p.push_back(c.p);
  const std::vector<double> adj = HolmAdjust(p);
  for (std::size_t i = 0; i < rows->size(); ++i) (*rows)[i].p_holm = adj[i];
  for (std::size_t m = 0; m < Metrics().size(); ++m) {
    std::vector<double> pm;
    for (const Comparison& c : *rows) pm.push_back(c.metrics[m].test.n_nonzero > 0 ? c.metrics[m].test.p : -1.0);
    const std::vector<double> am = HolmAdjust(pm);
    for (std::size_t i = 0; i < rows->size(); ++i) (*rows)[i].metrics[m].p_holm = am[i] < 0.0 ? 1.0 : am[i];
  }
}

std::string DefaultReference(const std::vector<Arm>& arms, const std::vector<std::string>& preferred) {
  for (const std::string& m : preferred)
    for (const Arm& a : arms)
      if (a.campaign == 0 && a.method == m) return a.label;
  return arms.empty() ? "" : arms.front().label;
}

// Every (reference, other) pair of arms, in order; Holm over all of them.
std::vector<Comparison> CompareAll(const std::vector<CampaignData>& campaigns, const std::vector<Arm>& arms,
                                   const std::vector<std::pair<std::size_t, std::size_t>>& pairs,
                                   std::string* seed_error) {
  std::vector<const std::vector<TrialRecord>*> sets;
  for (const CampaignData& c : campaigns) sets.push_back(&c.rows);
  const std::vector<std::string> cells = CellOrder(sets);
  std::vector<Comparison> all;
  for (const auto& [x, y] : pairs) {
    const ArmRows rx = RowsOf(campaigns[arms[x].campaign].rows, arms[x].method);
    const ArmRows ry = RowsOf(campaigns[arms[y].campaign].rows, arms[y].method);
    for (Comparison& c : CompareArms(arms[x], rx, arms[y], ry, cells, seed_error)) all.push_back(std::move(c));
  }
  AdjustAll(&all);
  return all;
}

// The reference against every other arm (of `selected`, when not empty).
std::vector<std::pair<std::size_t, std::size_t>> AgainstReference(const std::vector<Arm>& arms, const std::string& reference,
                                                                   const std::vector<std::string>& selected) {
  std::size_t ref = 0;
  for (std::size_t i = 0; i < arms.size(); ++i)
    if (arms[i].label == reference) ref = i;
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < arms.size(); ++i) {
    if (i == ref) continue;
    if (!selected.empty() && std::find(selected.begin(), selected.end(), arms[i].label) == selected.end()) continue;
    pairs.push_back({ref, i});
  }
  return pairs;
}

// Across campaigns without --methods or --reference: each method of the first campaign against
// the same method of every later campaign that has it (one method, two builds or settings).
std::vector<std::pair<std::size_t, std::size_t>> SameMethodAcross(const std::vector<Arm>& arms) {
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < arms.size(); ++i) {
    if (arms[i].campaign != 0) continue;
    for (std::size_t k = 0; k < arms.size(); ++k)
      if (arms[k].campaign != 0 && arms[k].method == arms[i].method) pairs.push_back({i, k});
  }
  return pairs;
}

// Methods of a campaign's rows in the paper's order.
std::vector<std::string> MethodsOf(const std::vector<TrialRecord>& rows) {
  std::set<std::string> m;
  for (const TrialRecord& r : rows) m.insert(r.method);
  return campaign::OrderMethods({m.begin(), m.end()});
}

// --as: "CAMPAIGN:method=label,..." -> (campaign index, method) -> label.
bool ParseAs(const std::string& as, const std::vector<CampaignData>& campaigns,
             std::map<std::pair<std::size_t, std::string>, std::string>* out, std::string* error) {
  if (as.empty()) return true;
  for (const std::string& item : Split(as, ',')) {
    const std::size_t colon = item.rfind(':', item.find('='));
    const std::size_t eq = item.find('=');
    if (colon == std::string::npos || eq == std::string::npos || eq < colon || colon == 0 || eq == colon + 1 ||
        eq + 1 == item.size()) {
      *error = "--as: '" + item + "' is not CAMPAIGN:method=label";
      return false;
    }
    const std::string who = item.substr(0, colon), method = item.substr(colon + 1, eq - colon - 1),
                      label = item.substr(eq + 1);
    std::size_t k = campaigns.size();
    for (std::size_t i = 0; i < campaigns.size(); ++i)
      if (campaigns[i].label == who || campaigns[i].dir == who) k = i;
    if (k == campaigns.size()) {
      std::string names;
      for (const CampaignData& c : campaigns) names += (names.empty() ? "" : ", ") + c.label;
      *error = "--as: no campaign '" + who + "' (campaigns: " + names + ")";
      return false;
    }
    (*out)[{k, method}] = label;
  }
  return true;
}

bool ReadCampaign(const std::string& dir, CampaignData* c, std::string* error) {
  c->dir = dir;
  c->label = BaseName(dir);
  long torn = 0;
  if (!campaign::ReadTrialsCsv(dir + "/trials.csv", &c->rows, error, &torn)) return false;
  std::string meta;
  campaign::ReadFileText(dir + "/meta.json", &meta);
  if (!meta.empty()) {
    std::string e;
    if (!campaign::DecisiveConfigFromMeta(meta, &c->config, &e)) {
      *error = dir + "/meta.json: " + e;
      return false;
    }
    c->has_meta = true;
    c->config_hash = campaign::ConfigHash(c->config);
    const json j = json::parse(meta, nullptr, false);
    if (j.is_object() && j.contains("git_revision") && j["git_revision"].is_string())
      c->revision = j["git_revision"].get<std::string>();
  }
  return true;
}

std::string Num(double v, int decimals) { return bench::FixedText(v, decimals); }

std::string CellName(const std::string& cell) { return cell.empty() ? "-" : cell; }

std::string TransitionsText(const Comparison& c) {
  std::string s;
  for (const OutcomeTransition& t : c.transitions)
    s += (s.empty() ? "" : "; ") + t.from + " -> " + t.to + ": " + std::to_string(t.count);
  return s;
}

std::string MetricCell(const MetricComparison& m, int decimals) {
  if (m.n == 0) return "-";
  std::string s = Num(m.median.median, decimals) + " [" + Num(m.median.lo, decimals) + ", " +
                  Num(m.median.hi, decimals) + "]" + (m.median.covered ? "" : "*");
  s += m.test.n_nonzero == 0 ? " p=1" : " p=" + PValueText(m.test.p) + " (" + PValueText(m.p_holm) + ")";
  return s;
}

std::string Markdown(const CompareResult& r, const Equivalence* equivalence) {
  std::ostringstream o;
  o << "# Paired comparison\n\n";
  for (const CampaignData& c : r.campaigns) {
    o << "- campaign `" << c.label << "` (" << c.dir << ")";
    if (c.has_meta) o << ": config hash " << c.config_hash << ", revision " << (c.revision.empty() ? "unknown" : c.revision);
    o << "\n";
  }
  o << "\n" << MethodStatement() << "\n";
  o << "## Success (A - B), exact McNemar\n\n";
  o << "| cell | obstacles | A | B | n | A ok | B ok | A only (b) | B only (c) | A - B [95% CI] | p | p Holm |\n";
  o << "|---|---:|---|---|---:|---:|---:|---:|---:|---|---:|---:|\n";
  for (const Comparison& c : r.comparisons)
    o << "| " << CellName(c.cell) << " | " << c.obstacles << " | " << c.a << " | " << c.b << " | " << c.n << " | "
      << c.success_a << " | " << c.success_b << " | " << c.only_a << " | " << c.only_b << " | "
      << Num(100.0 * c.difference, 1) << " % [" << Num(100.0 * c.difference_ci.lo, 1) << ", "
      << Num(100.0 * c.difference_ci.hi, 1) << "] | " << PValueText(c.p) << " | " << PValueText(c.p_holm) << " |\n";
  o << "\n## Where both succeed (A - B): median [95% CI] p (p Holm)\n\n";
  o << "| cell | obstacles | A | B | both ok | path length (m) | flight time (s) | replans | backups |\n";
  o << "|---|---:|---|---|---:|---|---|---|---|\n";
  for (const Comparison& c : r.comparisons) {
    o << "| " << CellName(c.cell) << " | " << c.obstacles << " | " << c.a << " | " << c.b << " | " << c.both;
    for (std::size_t m = 0; m < c.metrics.size(); ++m) o << " | " << MetricCell(c.metrics[m], m < 2 ? 2 : 1);
    o << " |\n";
  }
  o << "\n`*`: fewer than 6 pairs, the interval is [min, max] (below 95 % coverage).\n";
  o << "\n## Outcome transitions (A -> B, trials whose outcomes differ)\n\n";
  o << "| cell | obstacles | A | B | transitions | trials (A -> B) |\n|---|---:|---|---|---|---|\n";
  for (const Comparison& c : r.comparisons) {
    std::string trials;
    for (const DiscordantTrial& d : c.discordant)
      trials += (trials.empty() ? "" : ", ") + std::to_string(d.trial);
    o << "| " << CellName(c.cell) << " | " << c.obstacles << " | " << c.a << " | " << c.b << " | "
      << (c.transitions.empty() ? "none" : TransitionsText(c)) << " | " << (trials.empty() ? "-" : trials) << " |\n";
  }
  if (equivalence) o << EquivalenceMarkdown(*equivalence);
  return o.str();
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

std::string Csv(const CompareResult& r) {
  std::ostringstream o;
  o << "cell,obstacles,method_a,method_b,n,success_a,success_b,both,a_only,b_only,neither,difference,difference_lo,"
       "difference_hi,p_mcnemar,p_mcnemar_holm";
  for (const MetricColumn& m : Metrics())
    for (const char* part : {"_n", "_median", "_lo", "_hi", "_p", "_p_holm"}) o << "," << m.name << part;
  o << ",transitions\n";
  for (const Comparison& c : r.comparisons) {
    o << CsvField(c.cell) << "," << c.obstacles << "," << CsvField(c.a) << "," << CsvField(c.b) << "," << c.n << ","
      << c.success_a << "," << c.success_b << "," << c.both << "," << c.only_a << "," << c.only_b << "," << c.neither
      << "," << Num(c.difference, 6) << "," << Num(c.difference_ci.lo, 6) << "," << Num(c.difference_ci.hi, 6) << ","
      << Num(c.p, 6) << "," << Num(c.p_holm, 6);
    for (const MetricComparison& m : c.metrics) {
      o << "," << m.n;
      if (m.n == 0) o << ",,,,,";
      else
        o << "," << Num(m.median.median, 6) << "," << Num(m.median.lo, 6) << "," << Num(m.median.hi, 6) << ","
          << Num(m.test.p, 6) << "," << Num(m.p_holm, 6);
    }
    std::string t;
    for (const OutcomeTransition& x : c.transitions)
      t += (t.empty() ? "" : ";") + x.from + ">" + x.to + ":" + std::to_string(x.count);
    o << "," << CsvField(t) << "\n";
  }
  return o.str();
}

std::string Json(const CompareResult& r, const Equivalence* equivalence) {
  json j;
  j["methods"] = MethodStatement();
  j["campaigns"] = json::array();
  for (const CampaignData& c : r.campaigns)
    j["campaigns"].push_back({{"dir", c.dir}, {"label", c.label}, {"config_hash", c.config_hash}, {"revision", c.revision}});
  j["arms"] = json::array();
  for (const Arm& a : r.arms)
    j["arms"].push_back({{"label", a.label}, {"campaign", r.campaigns[a.campaign].label}, {"method", a.method}});
  j["comparisons"] = json::array();
  for (const Comparison& c : r.comparisons) {
    json x = {{"cell", c.cell},          {"obstacles", c.obstacles}, {"a", c.a},
              {"b", c.b},                {"n", c.n},                 {"success_a", c.success_a},
              {"success_b", c.success_b}, {"both", c.both},          {"a_only", c.only_a},
              {"b_only", c.only_b},      {"neither", c.neither},     {"difference", c.difference},
              {"difference_ci", {c.difference_ci.lo, c.difference_ci.hi}},
              {"p_mcnemar", c.p},        {"p_mcnemar_holm", c.p_holm}};
    x["metrics"] = json::object();
    for (const MetricComparison& m : c.metrics)
      x["metrics"][m.name] = {{"n", m.n},
                              {"median", m.median.median},
                              {"ci", {m.median.lo, m.median.hi}},
                              {"ci_coverage", m.median.coverage},
                              {"n_nonzero", m.test.n_nonzero},
                              {"w_plus", m.test.w_plus},
                              {"p", m.test.p},
                              {"p_holm", m.p_holm}};
    x["transitions"] = json::array();
    for (const OutcomeTransition& t : c.transitions)
      x["transitions"].push_back({{"a", t.from}, {"b", t.to}, {"count", t.count}});
    x["discordant"] = json::array();
    for (const DiscordantTrial& d : c.discordant)
      x["discordant"].push_back({{"trial", d.trial}, {"seed", d.seed}, {"a", d.outcome_a}, {"b", d.outcome_b}});
    j["comparisons"].push_back(std::move(x));
  }
  if (equivalence) j["equivalence"] = EquivalenceJson(*equivalence);
  return j.dump(2) + "\n";
}

}  // namespace

std::string PValueText(double p) {
  if (p < 0.0001) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1e", p);
    return buf;
  }
  return Num(p, 4);
}

std::string MethodStatement() {
  return "Pairs: the trials of A and B with the same cell, obstacle count and trial index (the same world and "
         "seed). Success: exact McNemar test (two-sided binomial test at 1/2 on the discordant pairs b = A only, "
         "c = B only; p = 1 when b + c = 0); 95 % interval of the paired difference of success rates A - B by "
         "Newcombe's method 10 (Newcombe, Stat. Med. 17, 1998: Wilson score intervals with the phi correction). "
         "Path length, flight time, replans, backups: differences A - B over the pairs where both succeed; median "
         "with its distribution-free 95 % interval from order statistics (binomial, exact coverage >= 95 %); "
         "p from the exact Wilcoxon signed-rank test (zero differences dropped, ties at mid-ranks, exact "
         "permutation distribution of the given ranks). Multiple comparisons: Holm's step-down adjustment over "
         "every row shown, separately for the success test and for each metric's test (p Holm).\n";
}

bool ParseCompareFormat(const std::string& s, CompareFormat* out) {
  if (s == "md") *out = CompareFormat::kMarkdown;
  else if (s == "csv") *out = CompareFormat::kCsv;
  else if (s == "json") *out = CompareFormat::kJson;
  else return false;
  return true;
}

std::string RenderCompare(const CompareResult& result, CompareFormat format, const Equivalence* equivalence) {
  switch (format) {
    case CompareFormat::kMarkdown: return Markdown(result, equivalence);
    case CompareFormat::kCsv: return Csv(result);
    case CompareFormat::kJson: return Json(result, equivalence);
  }
  return "";
}

CompareResult CompareMethods(const std::vector<TrialRecord>& rows, const std::string& reference) {
  CompareResult r;
  CampaignData c;
  c.rows = rows;
  r.campaigns.push_back(std::move(c));
  for (const std::string& m : MethodsOf(rows)) r.arms.push_back({m, 0, m});
  const bool known = std::any_of(r.arms.begin(), r.arms.end(), [&](const Arm& a) { return a.label == reference; });
  if (!r.arms.empty())
    r.comparisons = CompareAll(r.campaigns, r.arms, AgainstReference(r.arms, known ? reference : DefaultReference(r.arms, {}), {}),
                               nullptr);
  r.campaigns.front().rows.clear();
  return r;
}

int Compare(const CompareRequest& rq, CompareResult* out, std::string* error) {
  CompareResult r;
  for (const std::string& dir : rq.dirs) {
    CampaignData c;
    if (!ReadCampaign(dir, &c, error)) return 2;
    r.campaigns.push_back(std::move(c));
  }
  // Distinct labels: the base name, else the path as given.
  for (std::size_t i = 0; i < r.campaigns.size(); ++i)
    for (std::size_t k = 0; k < r.campaigns.size(); ++k)
      if (i != k && BaseName(r.campaigns[i].dir) == BaseName(r.campaigns[k].dir)) r.campaigns[i].label = r.campaigns[i].dir;
  if (r.campaigns.size() > 1) {
    for (const CampaignData& c : r.campaigns)
      if (!c.has_meta) {
        *error = c.dir + "/meta.json: missing (across campaigns, each needs the meta.json `spotsim run` or `merge` wrote)";
        return 2;
      }
    for (std::size_t i = 1; i < r.campaigns.size(); ++i) {
      campaign::DecisiveConfig a = r.campaigns[0].config, b = r.campaigns[i].config;
      a.methods.clear();
      b.methods.clear();
      const std::vector<std::string> diff = campaign::ConfigDifferences(a, b);
      if (!diff.empty()) {
        std::string keys;
        for (const std::string& k : diff) keys += (keys.empty() ? "" : ", ") + k;
        *error = r.campaigns[0].dir + " and " + r.campaigns[i].dir +
                 " did not fly the same worlds (not paired); they differ in: " + keys;
        return 2;
      }
    }
  }
  std::map<std::pair<std::size_t, std::string>, std::string> as;
  if (!ParseAs(rq.as, r.campaigns, &as, error)) return 2;
  std::map<std::string, int> name_count;
  std::vector<std::vector<std::string>> methods;
  for (const CampaignData& c : r.campaigns) {
    methods.push_back(MethodsOf(c.rows));
    for (const std::string& m : methods.back()) ++name_count[m];
  }
  std::set<std::string> labels;
  for (std::size_t k = 0; k < r.campaigns.size(); ++k)
    for (const std::string& m : methods[k]) {
      const auto it = as.find({k, m});
      const std::string label = it != as.end() ? it->second
                                : name_count[m] > 1 ? r.campaigns[k].label + ":" + m
                                                    : m;
      if (!labels.insert(label).second) {
        *error = "two methods are labelled '" + label + "' (rename one with --as CAMPAIGN:method=label)";
        return 2;
      }
      r.arms.push_back({label, k, m});
    }
  for (const auto& [key, label] : as)
    if (std::find(methods[key.first].begin(), methods[key.first].end(), key.second) == methods[key.first].end()) {
      *error = "--as: campaign '" + r.campaigns[key.first].label + "' has no method '" + key.second + "'";
      return 2;
    }
  auto known = [&](const std::string& l) { return labels.count(l) > 0; };
  auto label_list = [&] {
    std::string s;
    for (const Arm& a : r.arms) s += (s.empty() ? "" : ", ") + a.label;
    return s;
  };
  for (const std::string& m : rq.methods)
    if (!known(m)) {
      *error = "--methods: no method '" + m + "' (methods: " + label_list() + ")";
      return 2;
    }
  std::string reference = rq.reference;
  if (reference.empty()) reference = rq.methods.empty() ? DefaultReference(r.arms, rq.preferred_references) : rq.methods.front();
  if (!known(reference)) {
    *error = "--reference: no method '" + reference + "' (methods: " + label_list() + ")";
    return 2;
  }
  const bool same_method = r.campaigns.size() > 1 && rq.methods.empty() && rq.reference.empty() &&
                           !SameMethodAcross(r.arms).empty();
  std::string seed_error;
  r.comparisons = CompareAll(r.campaigns, r.arms,
                             same_method ? SameMethodAcross(r.arms) : AgainstReference(r.arms, reference, rq.methods),
                             &seed_error);
  if (!seed_error.empty()) {
    *error = seed_error;
    return 2;
  }
  if (r.comparisons.empty()) {
    *error = "nothing to compare: no other method shares a trial with '" + reference + "' (methods: " + label_list() + ")";
    return 2;
  }
  for (CampaignData& c : r.campaigns) c.rows.clear();
  *out = std::move(r);
  return 0;
}

}  // namespace spot::compare
