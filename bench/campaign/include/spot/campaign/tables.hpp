// The paper's tables from trials.csv rows: Table I (success rate per method and obstacle count,
// with Wilson 95 % intervals and n) plus the failure breakdown, and Table II (length, replans,
// backups, time over the successful trials, mean and median). Markdown also shows the paper's
// numbers (docs/paper-benchmark.md) beside ours.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "spot/core/dynamic_limits.hpp"
#include "spot/core/method_descriptor.hpp"

#include "spot/bench/trial.hpp"

namespace spot::campaign {

enum class TableFormat { kMarkdown, kLatex, kCsv };

// "md" | "latex" | "csv". False when unknown.
bool ParseTableFormat(const std::string& s, TableFormat* out);

// What the tables know of a method: its labels, its paper row and the paper's numbers, all from
// its descriptor (spot/core/method_descriptor.hpp). A variant has its own label and no paper row.
struct MethodLabelInfo {
  std::string name, label, latex_label;
  int paper_row = 0;
  std::map<int, double> paper_success_percent;
  std::map<int, PaperMeans> paper_means;
};
// The methods the tables, the report and `spotsim methods` label. The program sets them once from
// its method registry (bench/cli/main.cpp) before anything runs; a method not set shows its name.
void SetMethodLabels(std::vector<MethodLabelInfo> methods);
// Add or replace one (a campaign's variant).
void AddMethodLabel(MethodLabelInfo method);

// Methods in the paper's row order (paper_row of SetMethodLabels), then the others alphabetically.
std::vector<std::string> OrderMethods(std::vector<std::string> methods);

// The row label of a method as in the paper ("SPOT", "SPOT w/o backup", "wu2024ICRA (sogm)", ...).
std::string MethodLabel(const std::string& method);

// The paper's Table I success rate [%] for a method and count; negative when it has none.
double PaperSuccessPercent(const std::string& method, int obstacles);

// Render both tables (and the failure breakdown) in the given format. Rows may be in any order.
// Rows of a sweep are grouped by their cell (one set of tables per cell, in the cells' order).
// `caps` (method -> declared caps; optional) are shown beside the flown maxima. The failure
// breakdown groups failures by cause; Table II gives the share of failures caused by tracking.
std::string RenderTables(const std::vector<bench::TrialRecord>& rows, TableFormat format,
                         const std::map<std::string, DynamicLimits>& caps = {});

}  // namespace spot::campaign
