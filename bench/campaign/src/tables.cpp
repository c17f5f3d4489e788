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

const std::vector<std::string>& PaperOrder() {
  static const std::vector<std::string> kOrder = {"spot", "spot-nobackup", "sogm", "super-5", "super-1"};
  return kOrder;
}

// Reference section 1, Table II (SPOT means): length, replans, backups, time.
struct PaperAblation {
  double length_m, replans, backups, time_s;
};
bool PaperAblationFor(const std::string& method, int obstacles, PaperAblation* out) {
  if (method != "spot") return false;
  if (obstacles == 10) *out = {16.77, 3, 0, 19.13};
  else if (obstacles == 20) *out = {23.73, 11, 2, 34.56};
  else if (obstacles == 30) *out = {26.44, 23, 5, 50.9};
  else return false;
  return true;
}

std::string F(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

// One (method, obstacles) cell.
struct Cell {
  int n = 0, success = 0, dynamic = 0, stat = 0, ground = 0, other_collision = 0, timeout = 0, error = 0;
  std::vector<double> length, replans, backups, time;
};

struct Grid {
  std::vector<std::string> methods;
  std::vector<int> counts;
  std::map<std::pair<std::string, int>, Cell> cells;
  // The paper's numbers are shown only beside rows of the paper scenario (another scenario's
  // success rate is not comparable to them).
  bool paper_scenario = true;
};

Grid Tabulate(const std::vector<TrialRecord>& rows) {
  Grid g;
  std::set<std::string> methods;
  std::set<int> counts;
  for (const TrialRecord& r : rows) {
    if (r.scenario != "paper") g.paper_scenario = false;
    methods.insert(r.method);
    counts.insert(r.obstacles);
    Cell& c = g.cells[{r.method, r.obstacles}];
    ++c.n;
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
  if (m == "spot") return "SPOT";
  if (m == "spot-nobackup") return "SPOT-w/o backup";
  if (m == "sogm") return "\\cite{wu2024ICRA}";
  if (m == "super-5") return "\\cite{ren2025super}-5m/s";
  if (m == "super-1") return "\\cite{ren2025super}-1m/s";
  return LatexEscape(m);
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
  o << "\n## Failure breakdown (trials per outcome)\n\n"
       "| Method | Obstacles | n | success | collision dynamic | collision static | collision ground | "
       "timeout | error |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& m : g.methods) {
    for (int c : g.counts) {
      auto it = g.cells.find({m, c});
      if (it == g.cells.end()) continue;
      const Cell& k = it->second;
      o << "| " << MethodLabel(m) << " | " << c << " | " << k.n << " | " << k.success << " | " << k.dynamic
        << " | " << k.stat << " | " << k.ground + k.other_collision << " | " << k.timeout << " | " << k.error
        << " |\n";
    }
  }
  o << "\n## Table II: ablation over successful trials (mean / median)\n\n"
       "\"Replans\" counts switches into Initial mode after the first, \"Backup\" switches into Backup "
       "mode; n = successful trials. Paper (SPOT only) means in the last column.\n\n"
       "| Method | Obstacles | n | Length (m) | Replans | Backup | Time (s) | paper: length, replans, backup, time |\n"
       "|---|---|---|---|---|---|---|---|\n";
  for (const std::string& m : g.methods) {
    for (int c : g.counts) {
      auto it = g.cells.find({m, c});
      if (it == g.cells.end()) continue;
      const Cell& k = it->second;
      auto mm = [&](const std::vector<double>& v, const char* fmt) {
        if (v.empty()) return std::string("-");
        return F(fmt, Mean(v)) + " / " + F(fmt, Median(v));
      };
      o << "| " << MethodLabel(m) << " | " << c << " | " << k.success << " | " << mm(k.length, "%.2f") << " | "
        << mm(k.replans, "%.1f") << " | " << mm(k.backups, "%.1f") << " | " << mm(k.time, "%.2f") << " | ";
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
       "\\begin{tabular}{llccccc}\n\\toprule\n\\textbf{Method} & \\textbf{Obstacles} & $n$ & \\textbf{Length (m)} & "
       "\\textbf{Replans} & \\textbf{Backup} & \\textbf{Time (s)} \\\\\n\\midrule\n";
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
        << mm(k.replans, "%.1f") << " & " << mm(k.backups, "%.1f") << " & " << mm(k.time, "%.2f") << " \\\\\n";
    }
  }
  o << "\\bottomrule\n\\end{tabular}%\n}\n\\end{table}\n";
}

void Csv(const Grid& g, std::ostringstream& o) {
  o << "table,method,obstacles,metric,value,n\n";
  for (const std::string& m : g.methods) {
    for (int c : g.counts) {
      auto it = g.cells.find({m, c});
      if (it == g.cells.end()) continue;
      const Cell& k = it->second;
      const Interval w = WilsonInterval(k.success, k.n);
      auto row = [&](const char* table, const char* metric, double v, int n) {
        o << table << "," << m << "," << c << "," << metric << "," << F("%.6g", v) << "," << n << "\n";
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
      row("failures", "error", k.error, k.n);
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
    const auto& o = PaperOrder();
    const auto it = std::find(o.begin(), o.end(), m);
    return static_cast<int>(it - o.begin());
  };
  std::sort(methods.begin(), methods.end(), [&](const std::string& a, const std::string& b) {
    const int ra = rank(a), rb = rank(b);
    return ra != rb ? ra < rb : a < b;
  });
  methods.erase(std::unique(methods.begin(), methods.end()), methods.end());
  return methods;
}

std::string MethodLabel(const std::string& m) {
  if (m == "spot") return "SPOT";
  if (m == "spot-nobackup") return "SPOT w/o backup";
  if (m == "sogm") return "wu2024ICRA (sogm)";
  if (m == "super-5") return "SUPER 5 m/s";
  if (m == "super-1") return "SUPER 1 m/s";
  return m;
}

double PaperSuccessPercent(const std::string& m, int obstacles) {
  static const std::map<std::string, std::array<double, 3>> kTable = {
      {"spot", {100.0, 92.0, 80.2}},   {"spot-nobackup", {94.2, 82.4, 52.2}}, {"sogm", {100.0, 71.3, 57.1}},
      {"super-5", {100.0, 70.0, 62.2}}, {"super-1", {52.2, 42.8, 10.2}}};
  const auto it = kTable.find(m);
  if (it == kTable.end()) return -1.0;
  if (obstacles == 10) return it->second[0];
  if (obstacles == 20) return it->second[1];
  if (obstacles == 30) return it->second[2];
  return -1.0;
}

std::string RenderTables(const std::vector<TrialRecord>& rows, TableFormat format) {
  const Grid g = Tabulate(rows);
  std::ostringstream o;
  switch (format) {
    case TableFormat::kMarkdown: Markdown(g, o); break;
    case TableFormat::kLatex: Latex(g, o); break;
    case TableFormat::kCsv: Csv(g, o); break;
  }
  return o.str();
}

}  // namespace spot::campaign
