// `spotsim report DIR`: a self-contained static page of a campaign (DIR/report/index.html with its
// images beside it; no server, no JavaScript, no network): per sweep cell (named in every heading
// and id), Table I with Wilson intervals, the failure breakdown (every outcome), Table II as
// `spotsim table` has it (flown maxima with caps and flags); the paired comparison of
// spot::compare (each discordant trial linked to its gallery entry); the figures of
// scripts/figures.py; and a gallery of every failed trial, per cell, with GIF clips of its last
// seconds (top and chase), its outcome and message in the heading, its trials.csv row folded
// below, a link to its trace, and for the trials without a clip the exact command that makes one
// (or, without a trace, that retraces the trial). The numbers come from spot::campaign's table
// code (RenderTables, csv format), not recomputed.
#pragma once

#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "spot/core/dynamic_limits.hpp"

namespace spot::report {

// What `spotsim report` was asked for.
struct ReportRequest {
  // The campaign folder (DIR/trials.csv; DIR/meta.json, DIR/traces/, DIR/figures/ when present).
  std::string dir;
  // Output folder (default DIR/report): index.html, clips/*.gif, figures/*.png.
  std::string out_dir;
  // Clips to render at most (< 0: every failed trial with a trace). The first failure of each
  // (method, obstacle count) comes first, then the rest in canonical order.
  int max_clips = -1;
  // Clip window [s], frame rate and size.
  double clip_last_s = 8.0;
  double clip_fps = 5.0;
  int clip_width_px = 320;
  int clip_height_px = 240;
  // The spotsim shown in commands.
  std::string spotsim = "build/bin/spotsim";
  // Run scripts/figures.py (from this source tree) when DIR/figures/ has no PNG; "" = never. A
  // failure of the script is a warning on log and on the page, not an error.
  std::string figures_script;
  // Declared caps by method (Table II shows them and flags flown maxima above 1.15x, as `table`).
  std::map<std::string, DynamicLimits> method_caps;
  // The method the comparison section compares every other with (spot::compare; spotsim sets the
  // registry's first paper method; absent from the rows or empty: the first method).
  std::string compare_reference;
};

// One CSV file read by header: the column names and each row's cells.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  // Column index of a name, -1 when absent.
  int column(const std::string& name) const;
};

// Parse CSV text (RFC 4180 quoting; a last line without newline is dropped as torn). False with
// *error on a quote left open or a row whose cell count differs from the header's.
bool ParseCsv(const std::string& text, CsvTable* out, std::string* error);

// The command that reruns one trial of a campaign with a trace: a one-cell campaign of trial+1
// trials whose shard trial/(trial+1) is exactly that trial (same seed, same world).
std::string RetraceCommand(const std::string& spotsim, const std::string& scenario_file, const std::string& method,
                           int obstacles, int trial, const std::string& campaign_seed, const std::string& out_dir);

// Write the report. Exit codes of the CLI: 0 done, 2 bad input (no DIR/trials.csv, malformed
// rows, bad options; nothing written), 1 internal failure. Progress lines go to log.
int WriteReport(const ReportRequest& request, std::ostream& log, std::ostream& err);

}  // namespace spot::report
