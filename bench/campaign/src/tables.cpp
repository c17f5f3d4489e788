// Table I and Table II. Every trial of a cell counts in n, errors included: an error is a
// failure of the method's pipeline, not a trial to drop (dropping them would flatter a crashing
// planner). Table II, as in the paper, averages over successful trials only.
#include "spot/campaign/tables.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "spot/campaign/stats.hpp"

namespace spot::campaign {

using bench::CollisionWith;
using bench::Outcome;
using bench::TrialRecord;

namespace {

// The labels set by SetMethodLabels (process-wide: set once before anything runs).
std::map<std::string, MethodLabelInfo>& Labels() {
  static std::map<std::string, MethodLabelInfo> labels;
  return labels;
}

const MethodLabelInfo* LabelsOf(const std::string& m) {
  const auto it = Labels().find(m);
  return it == Labels().end() ? nullptr : &it->second;
}

// The paper's Table II means of a method (its descriptor's paper_means; docs/paper-benchmark.md).
using PaperAblation = PaperMeans;
bool PaperAblationFor(const std::string& method, int obstacles, PaperAblation* out) {
  const MethodLabelInfo* l = LabelsOf(method);
  if (!l) return false;
  const auto it = l->paper_means.find(obstacles);
  if (it == l->paper_means.end()) return false;
  *out = it->second;
  return true;
}

std::string F(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

// One (method, obstacles) cell.
struct Cell {
  int n = 0, success = 0, dynamic = 0, stat = 0, ground = 0, other_collision = 0, timeout = 0, error = 0,
      out_of_bounds = 0;
  // Failures by cause (results/SCHEMA.md "failure_cause"); a collision read from a file written
  // before the column existed is unattributed.
  std::map<bench::FailureCause, int> causes;
  int unattributed = 0;
  int failures() const { return n - success; }
  std::vector<double> length, replans, backups, time;
  // Flown maxima over every trial of the cell.
  double max_speed = 0.0, max_accel = 0.0;
};

struct Grid {
  std::vector<std::string> methods;
  std::vector<int> counts;
  std::map<std::pair<std::string, int>, Cell> cells;
  // The paper's numbers are shown only beside rows of the paper scenario (another scenario's
  // success rate is not comparable to them).
  bool paper_scenario = true;
  // Declared caps by method (may be empty).
  std::map<std::string, DynamicLimits> caps;
};

// The failures' causes in the order of the breakdown's columns.

int CauseCount(const Cell& k, bench::FailureCause c) {
  const auto it = k.causes.find(c);
  return it == k.causes.end() ? 0 : it->second;
}

// Share of the cell's failures whose cause is tracking, "-" without failures (replaces the flag
// of flown maxima above 1.15x the cap, which marked every cell: the peaks are the inner loop's
// ripple, not what makes trials fail).
std::string TrackingShare(const Cell& k) {
  if (k.failures() == 0) return "-";
  return F("%.0f %%", 100.0 * CauseCount(k, bench::FailureCause::kTracking) / k.failures());
}

Grid Tabulate(const std::vector<TrialRecord>& rows, const std::map<std::string, DynamicLimits>& caps) {
  Grid g;
  g.caps = caps;
  std::set<std::string> methods;
  std::set<int> counts;
  for (const TrialRecord& r : rows) {
    if (r.scenario != "paper") g.paper_scenario = false;
    methods.insert(r.method);
    counts.insert(r.obstacles);
    Cell& c = g.cells[{r.method, r.obstacles}];
    ++c.n;
    c.max_speed = std::max(c.max_speed, r.max_speed_mps);
    c.max_accel = std::max(c.max_accel, r.max_accel_mps2);
    if (r.outcome != Outcome::kSuccess) {
      if (r.failure_cause == bench::FailureCause::kNone) ++c.unattributed;
      else ++c.causes[r.failure_cause];
    }
    switch (r.outcome) {
      case Outcome::kSuccess:
        ++c.success;
        c.length.push_back(r.path_length_m);
        c.replans.push_back(r.replans);
        c.backups.push_back(r.backups);
        c.time.push_back(r.flight_time_s);
        break;
      case Outcome::kCollision:
        if (r.collision_with == CollisionWith::kDynamic) ++c.dynamic;
        else if (r.collision_with == CollisionWith::kStatic) ++c.stat;
        else if (r.collision_with == CollisionWith::kGround) ++c.ground;
        else ++c.other_collision;
        break;
      case Outcome::kTimeout: ++c.timeout; break;
      case Outcome::kError: ++c.error; break;
      case Outcome::kOutOfBounds: ++c.out_of_bounds; break;
    }
  }
  g.methods = OrderMethods({methods.begin(), methods.end()});
  g.counts = {counts.begin(), counts.end()};
  return g;
}

std::string LatexEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '_' || c == '%' || c == '&' || c == '#') o += '\\';
    o += c;
  }
  return o;
}

std::string LatexLabel(const std::string& m) {
  const MethodLabelInfo* l = LabelsOf(m);
  return l && !l->latex_label.empty() ? l->latex_label : LatexEscape(l ? l->label : m);
}

void Markdown(const Grid& g, std::ostringstream& o) {
  o << "## Table I: success rate (%)\n\n";
  o << "Wilson 95 % interval in brackets, n trials per cell (errors count as failures); "
       "the paper's value after \"paper\".\n\n| Method |";
  for (int c : g.counts) o << " " << c << " obstacles |";
  o << "\n|---|";
  for (std::size_t i = 0; i < g.counts.size(); ++i) o << "---|";
  o << "\n";
  for (const std::string& m : g.methods) {
    o << "| " << MethodLabel(m) << " |";
    for (int c : g.counts) {
      auto it = g.cells.find({m, c});
      if (it == g.cells.end()) {
        o << " - |";
        continue;
      }
      const Cell& cell = it->second;
      const Interval w = WilsonInterval(cell.success, cell.n);
      o << " " << F("%.1f", 100.0 * cell.success / cell.n) << " [" << F("%.1f", 100 * w.lo) << ", "
        << F("%.1f", 100 * w.hi) << "] n=" << cell.n;
      const double paper = g.paper_scenario ? PaperSuccessPercent(m, c) : -1.0;
      if (paper >= 0) o << " (paper " << F("%.1f", paper) << ")";
      o << " |";
    }
    o << "\n";
  }
  o << "\n## Failure breakdown (trials per cause)\n\n"
       "Causes as the loop attributes them (results/SCHEMA.md \"failure_cause\"): planner (the reference "
       "itself came within the vehicle radius of the obstacle), tracking (the reference was clear, the body "
       "was not), prediction (clear of the tracked motion, not of the true one), perception (the obstacle "
       "was not tracked at the last plan), deadlock (timeout), bounds (out of bounds), error; "
       "\"unattributed\": collisions of a file written before the cause was recorded.\n\n"
       "| Method | Obstacles | n | success | planner | tracking | prediction | perception | deadlock | "
       "bounds | error | unattributed |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& m : g.methods) {
    for (int c : g.counts) {
      auto it = g.cells.find({m, c});
      if (it == g.cells.end()) continue;
      const Cell& k = it->second;
      o << "| " << MethodLabel(m) << " | " << c << " | " << k.n << " | " << k.success << " |";
      for (bench::FailureCause cause : bench::kFailureCauses) o << " " << CauseCount(k, cause) << " |";
      o << " " << k.unattributed << " |\n";
    }
  }
  o << "\n## Table II: ablation over successful trials (mean / median)\n\n"
       "\"Replans\" counts Initial plans handed over and flown after the first, \"Backup\" backup "
       "flights (results/SCHEMA.md); n = successful trials. Paper (SPOT only) means in the last column. \"Flown max\": the "
       "largest speed and acceleration the loop measured over all trials of the cell (cap in brackets); "
       "\"Tracking failures\": the share of the cell's failures whose cause is tracking.\n\n"
       "| Method | Obstacles | n | Length (m) | Replans | Backup | Time (s) | Flown max speed (m/s) | "
       "Flown max accel (m/s^2) | Tracking failures | paper: length, replans, backup, time |\n"
       "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& m : g.methods) {
    for (int c : g.counts) {
      auto it = g.cells.find({m, c});
      if (it == g.cells.end()) continue;
      const Cell& k = it->second;
      auto mm = [&](const std::vector<double>& v, const char* fmt) {
        if (v.empty()) return std::string("-");
        return F(fmt, Mean(v)) + " / " + F(fmt, Median(v));
      };
      const auto cap = g.caps.find(m);
      auto capped = [&](double v, double cap_value) {
        return F("%.2f", v) + (cap == g.caps.end() ? std::string() : " [" + F("%.2g", cap_value) + "]");
      };
      o << "| " << MethodLabel(m) << " | " << c << " | " << k.success << " | " << mm(k.length, "%.2f") << " | "
        << mm(k.replans, "%.1f") << " | " << mm(k.backups, "%.1f") << " | " << mm(k.time, "%.2f") << " | "
        << capped(k.max_speed, cap == g.caps.end() ? 0.0 : cap->second.max_speed_mps) << " | "
        << capped(k.max_accel, cap == g.caps.end() ? 0.0 : cap->second.max_accel_mps2) << " | " << TrackingShare(k)
        << " | ";
      PaperAblation p;
      if (g.paper_scenario && PaperAblationFor(m, c, &p)) {
        o << F("%.2f", p.length_m) << ", " << F("%.0f", p.replans) << ", " << F("%.0f", p.backups) << ", "
          << F("%.2f", p.time_s);
      } else {
        o << "-";
      }
      o << " |\n";
    }
  }
}

void Latex(const Grid& g, std::ostringstream& o) {
  o << "% Generated by `spotsim table DIR --format latex`. Needs \\usepackage{booktabs}.\n";
  o << "\\begin{table}[t]\n\\centering\n\\caption{Comparison of success rates (\\%) across methods for "
       "environments with increasing obstacle densities (Wilson 95\\,\\% interval; $n$ trials per cell).}\n";
  o << "\\label{tab:success_rate}\n\\begin{tabular}{l" << std::string(g.counts.size(), 'c') << "}\n\\toprule\n";
  o << "\\textbf{Method}";
  for (int c : g.counts) o << " & \\textbf{" << c << " Obstacles}";
  o << " \\\\\n\\midrule\n";
  for (const std::string& m : g.methods) {
    o << LatexLabel(m);
    for (int c : g.counts) {
      auto it = g.cells.find({m, c});
      if (it == g.cells.end()) {
        o << " & --";
        continue;
      }
      const Cell& k = it->second;
      const Interval w = WilsonInterval(k.success, k.n);
      o << " & " << F("%.1f", 100.0 * k.success / k.n) << " {\\scriptsize [" << F("%.1f", 100 * w.lo) << ", "
        << F("%.1f", 100 * w.hi) << "], $n{=}" << k.n << "$}";
    }
    o << " \\\\\n";
  }
  o << "\\bottomrule\n\\end{tabular}\n\\end{table}\n\n";
  o << "\\begin{table}[t]\n\\centering\n\\caption{Ablation across obstacle densities (successful trials: "
       "mean, median in parentheses).}\n\\label{tab:spot_ablation}\n\\resizebox{\\columnwidth}{!}{%\n"
       "\\begin{tabular}{llccccccc}\n\\toprule\n\\textbf{Method} & \\textbf{Obstacles} & $n$ & \\textbf{Length (m)} & "
       "\\textbf{Replans} & \\textbf{Backup} & \\textbf{Time (s)} & $\\max|v|$ & $\\max|a|$ \\\\\n\\midrule\n";
  bool first_method = true;
  for (const std::string& m : g.methods) {
    if (!first_method) o << "\\midrule\n";
    first_method = false;
    for (int c : g.counts) {
      auto it = g.cells.find({m, c});
      if (it == g.cells.end()) continue;
      const Cell& k = it->second;
      auto mm = [&](const std::vector<double>& v, const char* fmt) {
        if (v.empty()) return std::string("--");
        return F(fmt, Mean(v)) + " (" + F(fmt, Median(v)) + ")";
      };
      o << LatexLabel(m) << " & " << c << " & " << k.success << " & " << mm(k.length, "%.2f") << " & "
        << mm(k.replans, "%.1f") << " & " << mm(k.backups, "%.1f") << " & " << mm(k.time, "%.2f") << " & "
        << F("%.2f", k.max_speed) << " & " << F("%.2f", k.max_accel) << " \\\\\n";
    }
  }
  o << "\\bottomrule\n\\end{tabular}%\n}\n\\end{table}\n";
}

void Csv(const Grid& g, const std::string& cell_name, bool header, std::ostringstream& o) {
  if (header) o << "table,method,obstacles,metric,value,n,cell\n";
  for (const std::string& m : g.methods) {
    for (int c : g.counts) {
      auto it = g.cells.find({m, c});
      if (it == g.cells.end()) continue;
      const Cell& k = it->second;
      const Interval w = WilsonInterval(k.success, k.n);
      auto row = [&](const char* table, const char* metric, double v, int n) {
        o << table << "," << m << "," << c << "," << metric << "," << F("%.6g", v) << "," << n << ",\""
          << cell_name << "\"\n";
      };
      row("I", "success_pct", 100.0 * k.success / k.n, k.n);
      row("I", "wilson_lo_pct", 100.0 * w.lo, k.n);
      row("I", "wilson_hi_pct", 100.0 * w.hi, k.n);
      const double paper = g.paper_scenario ? PaperSuccessPercent(m, c) : -1.0;
      if (paper >= 0) row("I", "paper_success_pct", paper, 50);
      row("failures", "collision_dynamic", k.dynamic, k.n);
      row("failures", "collision_static", k.stat, k.n);
      row("failures", "collision_ground", k.ground + k.other_collision, k.n);
      row("failures", "timeout", k.timeout, k.n);
      row("failures", "out_of_bounds", k.out_of_bounds, k.n);
      row("failures", "error", k.error, k.n);
      for (bench::FailureCause cause : bench::kFailureCauses)
        row("failures", (std::string("cause_") + bench::to_string(cause)).c_str(), CauseCount(k, cause), k.n);
      row("failures", "cause_unattributed", k.unattributed, k.n);
      row("flown", "max_speed_mps", k.max_speed, k.n);
      row("flown", "max_accel_mps2", k.max_accel, k.n);
      const auto cap = g.caps.find(m);
      if (cap != g.caps.end()) {
        row("flown", "cap_speed_mps", cap->second.max_speed_mps, k.n);
        row("flown", "cap_accel_mps2", cap->second.max_accel_mps2, k.n);
      }
      if (k.failures() > 0)
        row("failures", "tracking_share", static_cast<double>(CauseCount(k, bench::FailureCause::kTracking)) / k.failures(),
            k.failures());
      if (k.success > 0) {
        row("II", "length_m_mean", Mean(k.length), k.success);
        row("II", "length_m_median", Median(k.length), k.success);
        row("II", "replans_mean", Mean(k.replans), k.success);
        row("II", "replans_median", Median(k.replans), k.success);
        row("II", "backups_mean", Mean(k.backups), k.success);
        row("II", "backups_median", Median(k.backups), k.success);
        row("II", "time_s_mean", Mean(k.time), k.success);
        row("II", "time_s_median", Median(k.time), k.success);
      }
    }
  }
}

}  // namespace

bool ParseTableFormat(const std::string& s, TableFormat* out) {
  if (s == "md" || s == "markdown") *out = TableFormat::kMarkdown;
  else if (s == "latex" || s == "tex") *out = TableFormat::kLatex;
  else if (s == "csv") *out = TableFormat::kCsv;
  else return false;
  return true;
}

std::vector<std::string> OrderMethods(std::vector<std::string> methods) {
  auto rank = [](const std::string& m) {
    const MethodLabelInfo* l = LabelsOf(m);
    return l && l->paper_row > 0 ? l->paper_row : 1 << 30;
  };
  std::sort(methods.begin(), methods.end(), [&](const std::string& a, const std::string& b) {
    const int ra = rank(a), rb = rank(b);
    return ra != rb ? ra < rb : a < b;
  });
  methods.erase(std::unique(methods.begin(), methods.end()), methods.end());
  return methods;
}

void SetMethodLabels(std::vector<MethodLabelInfo> methods) {
  Labels().clear();
  for (MethodLabelInfo& m : methods) AddMethodLabel(std::move(m));
}

void AddMethodLabel(MethodLabelInfo method) {
  std::string key = method.name;
  Labels()[key] = std::move(method);
}

std::string MethodLabel(const std::string& m) {
  const MethodLabelInfo* l = LabelsOf(m);
  return l && !l->label.empty() ? l->label : m;
}

double PaperSuccessPercent(const std::string& m, int obstacles) {
  const MethodLabelInfo* l = LabelsOf(m);
  if (!l) return -1.0;
  const auto it = l->paper_success_percent.find(obstacles);
  return it == l->paper_success_percent.end() ? -1.0 : it->second;
}

std::string RenderTables(const std::vector<TrialRecord>& rows, TableFormat format,
                         const std::map<std::string, DynamicLimits>& caps) {
  // Cells in the order they first appear (the runner writes them in file order).
  std::vector<std::string> cells;
  for (const TrialRecord& r : rows)
    if (std::find(cells.begin(), cells.end(), r.cell) == cells.end()) cells.push_back(r.cell);
  if (cells.empty()) cells.push_back("");
  std::ostringstream o;
  bool first = true;
  for (const std::string& cell : cells) {
    std::vector<TrialRecord> subset;
    for (const TrialRecord& r : rows)
      if (r.cell == cell) subset.push_back(r);
    const Grid g = Tabulate(subset, caps);
    const bool titled = cells.size() > 1 || !cell.empty();
    switch (format) {
      case TableFormat::kMarkdown:
        if (titled) o << (first ? "" : "\n") << "# Cell: " << cell << "\n\n";
        Markdown(g, o);
        break;
      case TableFormat::kLatex:
        if (titled) o << (first ? "" : "\n") << "% Cell: " << cell << "\n";
        Latex(g, o);
        break;
      case TableFormat::kCsv: Csv(g, cell, first, o); break;
    }
    first = false;
  }
  return o.str();
}

}  // namespace spot::campaign
