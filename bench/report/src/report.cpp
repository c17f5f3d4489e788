// Why the tables go through RenderTables' csv format: Table I's intervals, the breakdown and
// Table II are defined once (bench/campaign/src/tables.cpp); the page formats those numbers and
// only adds what the tables do not have (the flown speed maxima, read by header name).
#include "spot/report/report.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "spot/campaign/csv.hpp"
#include "spot/cluster/job_scripts.hpp"
#include "spot/cluster/process.hpp"
#include "spot/campaign/runner.hpp"
#include "spot/campaign/stats.hpp"
#include "spot/campaign/tables.hpp"
#include "spot/compare/compare.hpp"
#include "spot/trace/trace_scene.hpp"

namespace spot::report {

namespace fs = std::filesystem;

int CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

bool ParseCsv(const std::string& text, CsvTable* out, std::string* error) {
  *out = CsvTable{};
  std::vector<std::vector<std::string>> lines;
  std::vector<std::string> row;
  std::string cell;
  bool quoted = false, any = false;
  int line_no = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') cell += '"', ++i;
      else if (c == '"') quoted = false;
      else cell += c;
      continue;
    }
    if (c == '"') quoted = true, any = true;
    else if (c == ',') row.push_back(cell), cell.clear(), any = true;
    else if (c == '\n') {
      row.push_back(cell);
      lines.push_back(row);
      row.clear(), cell.clear(), any = false;
      ++line_no;
    } else if (c != '\r') cell += c, any = true;
  }
  if (quoted) {
    *error = "line " + std::to_string(line_no) + ": a quoted cell is not closed";
    return false;
  }
  (void)any;  // a last line without newline is torn: dropped
  if (lines.empty()) {
    *error = "no header line";
    return false;
  }
  out->header = lines[0];
  for (std::size_t i = 1; i < lines.size(); ++i) {
    if (lines[i].size() == 1 && lines[i][0].empty()) continue;
    if (lines[i].size() != out->header.size()) {
      *error = "line " + std::to_string(i + 1) + ": " + std::to_string(lines[i].size()) + " cells, the header has " +
               std::to_string(out->header.size());
      return false;
    }
    out->rows.push_back(lines[i]);
  }
  return true;
}

std::string RetraceCommand(const std::string& spotsim, const std::string& scenario_file, const std::string& method,
                           int obstacles, int trial, const std::string& campaign_seed, const std::string& out_dir) {
  std::ostringstream c;
  c << spotsim << " run --scenario " << scenario_file << " --method " << method << " --obstacles " << obstacles
    << " --trials " << trial + 1 << " --shard " << trial << "/" << trial + 1 << " --seed " << campaign_seed
    << " --trace --out " << out_dir;
  return c.str();
}

namespace {

std::string Html(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string Fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

bool ReadText(const std::string& p, std::string* out) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return false;
  std::ostringstream s;
  s << in.rdbuf();
  *out = s.str();
  return true;
}

// scenario_file and campaign seed from meta.json (a merge's: from its first source).
void FindProvenance(const nlohmann::json& j, std::string* scenario_file, std::string* seed) {
  if (!j.is_object()) return;
  if (scenario_file->empty() && j.contains("scenario_file") && j["scenario_file"].is_string())
    *scenario_file = j["scenario_file"].get<std::string>();
  if (seed->empty() && j.contains("campaign") && j["campaign"].is_object() && j["campaign"].contains("seed") &&
      j["campaign"]["seed"].is_number_unsigned())
    *seed = std::to_string(j["campaign"]["seed"].get<std::uint64_t>());
  if (j.contains("source_meta") && j["source_meta"].is_array())
    for (const auto& s : j["source_meta"]) FindProvenance(s, scenario_file, seed);
}

// One number of the tables: a sweep's cells share methods and counts, so the cell is in the key.
struct Key {
  std::string table, cell, method, metric;
  int obstacles;
  bool operator<(const Key& o) const {
    return std::tie(table, cell, method, obstacles, metric) < std::tie(o.table, o.cell, o.method, o.obstacles, o.metric);
  }
};
struct Val {
  double value = 0;
  int n = 0;
};

// The HTML id part of each cell ("" without a sweep, so a plain campaign keeps its ids): the
// name with characters outside [A-Za-z0-9._=-] as '_', made unique by the cell's position.
std::map<std::string, std::string> CellIds(const std::vector<std::string>& cells) {
  std::map<std::string, std::string> ids;
  std::set<std::string> used;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    if (cells[k].empty()) {
      ids[cells[k]] = "";
      continue;
    }
    std::string id = cells[k];
    for (char& c : id)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_' || c == '=')) c = '_';
    if (!used.insert(id).second) id += "-" + std::to_string(k);
    used.insert(id);
    ids[cells[k]] = id;
  }
  return ids;
}

// "-<id>" of a cell, "" without a sweep: the suffix of its table ids.
std::string IdSuffix(const std::map<std::string, std::string>& ids, const std::string& cell) {
  const auto it = ids.find(cell);
  return it == ids.end() || it->second.empty() ? "" : "-" + it->second;
}

// One failed trial in the gallery.
struct Failure {
  std::size_t row = 0;  // index into the CSV rows
  bench::TrialRecord rec;
  std::string trace;  // path when it exists
  bool clip = false;
  std::string top_gif, chase_gif;  // relative to out_dir
};

const char* kStyle =
    "body{font-family:sans-serif;margin:1.5em;color:#222;max-width:1400px}"
    "table{border-collapse:collapse;margin:.5em 0 1.5em}td,th{border:1px solid #bbb;padding:3px 7px;"
    "text-align:right;font-size:13px}th{background:#eef}td.l,th.l{text-align:left}"
    ".fail{border:1px solid #ccc;margin:0 0 1.2em;padding:.6em}.fail img{margin-right:6px;border:1px solid #999}"
    "pre{background:#f4f4f4;padding:4px;white-space:pre-wrap;font-size:12px}"
    "img.figure{width:100%;max-width:1100px;height:auto;border:1px solid #ddd}figure{margin:0 0 1.2em}"
    ".msg{font-family:monospace;font-weight:normal;font-size:13px}.warning{color:#a00}.flag{color:#a00}";
const char* kStyle2 =
    ".row td,.row th{font-size:11px}.rowwrap{overflow-x:auto}.legend span{display:inline-block;width:12px;height:12px;margin:0 3px 0 10px}";

// The file name stem of a trial's clips and gallery entry: [<cell id>-]<method>-<obstacles>-<trial>.
std::string TrialStem(const bench::TrialRecord& r, const std::map<std::string, std::string>& cell_ids) {
  const auto it = cell_ids.find(r.cell);
  const std::string prefix = it == cell_ids.end() || it->second.empty() ? "" : it->second + "-";
  return prefix + r.method + "-" + std::to_string(r.obstacles) + "-" + std::to_string(r.trial);
}

// DIR/trials.csv as read: the table by header and its rows as trial records.
struct LoadedTrials {
  std::string csv_path;
  CsvTable csv;
  std::vector<bench::TrialRecord> recs;
};

// One CSV row's cells in the column order of campaign::TrialCsvColumns (idx: where each column
// is in the row), as one trials.csv line (the message quoted) for campaign::ParseTrialRow.
std::string CanonicalTrialLine(const std::vector<std::string>& row, const std::vector<int>& idx) {
  const std::vector<std::string>& cols = campaign::TrialCsvColumns();
  std::string line;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    std::string cell = row[static_cast<std::size_t>(idx[k])];
    if (cols[k] == "message") {
      std::string q = "\"";
      for (char ch : cell) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
      cell = q + "\"";
    }
    line += (k ? "," : "") + cell;
  }
  return line;
}

// Read and check DIR/trials.csv: every column of the contract present (by name, in any order),
// every row a trial, at least one row. 0, or 2 with the message on err.
int LoadTrials(const std::string& dir, LoadedTrials* out, std::ostream& err) {
  out->csv_path = (fs::path(dir) / "trials.csv").string();
  const std::string& csv_path = out->csv_path;
  std::string text;
  if (!fs::is_regular_file(csv_path) || !ReadText(csv_path, &text)) {
    err << "spotsim: error: " << csv_path << ": no such file (is " << dir << " a campaign folder?)\n";
    return 2;
  }
  std::string e;
  if (!ParseCsv(text, &out->csv, &e)) {
    err << "spotsim: error: " << csv_path << ": " << e << "\n";
    return 2;
  }
  std::vector<int> idx;
  for (const std::string& c : campaign::TrialCsvColumns()) idx.push_back(out->csv.column(c));
  // Columns appended by a later schema (failure_cause, max_tracking_error_m, rms_tracking_error_m)
  // may be missing altogether: files written before them are read with their defaults.
  constexpr std::size_t kSecondSchemaColumns = 20;
  if (idx.size() > kSecondSchemaColumns &&
      std::all_of(idx.begin() + kSecondSchemaColumns, idx.end(), [](int i) { return i < 0; }))
    idx.resize(kSecondSchemaColumns);
  for (std::size_t k = 0; k < idx.size(); ++k) {
    if (idx[k] < 0) {
      err << "spotsim: error: " << csv_path << ": no column '" << campaign::TrialCsvColumns()[k] << "'\n";
      return 2;
    }
  }
  for (std::size_t i = 0; i < out->csv.rows.size(); ++i) {
    bench::TrialRecord r;
    if (!campaign::ParseTrialRow(CanonicalTrialLine(out->csv.rows[i], idx), &r, &e)) {
      err << "spotsim: error: " << csv_path << ": line " << i + 2 << ": " << e << "\n";
      return 2;
    }
    out->recs.push_back(r);
  }
  if (out->recs.empty()) {
    err << "spotsim: error: " << csv_path << " has no trials\n";
    return 2;
  }
  return 0;
}

// The scenario file and campaign seed shown in commands: from DIR/meta.json, else the scenario's
// default file and the placeholder SEED.
void ReadProvenance(const std::string& dir, const bench::TrialRecord& r0, std::string* scenario_file,
                    std::string* seed) {
  std::string meta_text;
  if (ReadText((fs::path(dir) / "meta.json").string(), &meta_text)) {
    const nlohmann::json j = nlohmann::json::parse(meta_text, nullptr, false);
    if (!j.is_discarded()) FindProvenance(j, scenario_file, seed);
  }
  if (scenario_file->empty()) *scenario_file = "scenarios/" + r0.scenario + ".yaml";
  if (seed->empty()) *seed = "SEED";
}

// The numbers of RenderTables' csv format by (table, method, obstacles, metric), with the
// methods in canonical order and the obstacle counts ascending.
struct TableNumbers {
  std::map<Key, Val> num;
  std::vector<std::string> methods;
  std::vector<int> counts;
  std::vector<std::string> cells;             // in the order of trials.csv ("" without a sweep)
  std::map<std::string, std::string> cell_ids;  // CellIds(cells)
  // The value of one table cell into *v; false (v untouched) when the tables have none.
  bool get(const char* table, const std::string& cell, const std::string& method, int obstacles, const char* metric,
           Val* v) const {
    auto it = num.find(Key{table, cell, method, metric, obstacles});
    if (it == num.end()) return false;
    *v = it->second;
    return true;
  }
};

// 0, or 1 (internal error on err) when the table code's csv does not parse.
int LoadTableNumbers(const std::vector<bench::TrialRecord>& recs, const std::map<std::string, DynamicLimits>& caps,
                     TableNumbers* out, std::ostream& err) {
  CsvTable tab;
  std::string e;
  if (!ParseCsv(campaign::RenderTables(recs, campaign::TableFormat::kCsv, caps), &tab, &e)) {
    err << "spotsim: internal error: table csv: " << e << "\n";
    return 1;
  }
  std::set<std::string> method_set;
  std::set<int> count_set;
  for (const bench::TrialRecord& r : recs)
    if (std::find(out->cells.begin(), out->cells.end(), r.cell) == out->cells.end()) out->cells.push_back(r.cell);
  out->cell_ids = CellIds(out->cells);
  const int c_cell = tab.column("cell");
  for (const auto& r : tab.rows) {
    Key k{r[0], c_cell >= 0 ? r[static_cast<std::size_t>(c_cell)] : "", r[1], r[3], std::atoi(r[2].c_str())};
    out->num[k] = Val{std::strtod(r[4].c_str(), nullptr), std::atoi(r[5].c_str())};
    method_set.insert(r[1]);
    count_set.insert(k.obstacles);
  }
  out->methods = campaign::OrderMethods({method_set.begin(), method_set.end()});
  out->counts.assign(count_set.begin(), count_set.end());
  return 0;
}

// Every trial that did not succeed, with its trace when it exists, in canonical order (methods
// as in `methods`, then obstacles, then trial).
std::vector<Failure> ListFailures(const std::string& dir, const std::vector<bench::TrialRecord>& recs,
                                  const std::vector<std::string>& methods, const std::vector<std::string>& cells) {
  std::vector<Failure> fails;
  for (std::size_t i = 0; i < recs.size(); ++i) {
    if (recs[i].outcome == bench::Outcome::kSuccess) continue;
    Failure f;
    f.row = i;
    f.rec = recs[i];
    const std::string t = campaign::TracePath(dir, f.rec.method, f.rec.obstacles, f.rec.trial, f.rec.cell);
    if (fs::is_regular_file(t)) f.trace = t;
    fails.push_back(f);
  }
  std::sort(fails.begin(), fails.end(), [&](const Failure& a, const Failure& b) {
    const auto ca = std::find(cells.begin(), cells.end(), a.rec.cell) - cells.begin();
    const auto cb = std::find(cells.begin(), cells.end(), b.rec.cell) - cells.begin();
    const auto ma = std::find(methods.begin(), methods.end(), a.rec.method) - methods.begin();
    const auto mb = std::find(methods.begin(), methods.end(), b.rec.method) - methods.begin();
    return std::tie(ca, ma, a.rec.obstacles, a.rec.trial) < std::tie(cb, mb, b.rec.obstacles, b.rec.trial);
  });
  return fails;
}

// Mark which traced failures get clips: the first of each (cell, method, obstacle count) first, then
// the rest in order, at most max_clips (< 0: all).
void ChooseClips(int max_clips, std::vector<Failure>* fails) {
  std::vector<std::size_t> order;
  std::set<std::tuple<std::string, std::string, int>> first_seen;
  for (std::size_t i = 0; i < fails->size(); ++i) {
    const bench::TrialRecord& r = (*fails)[i].rec;
    if (!(*fails)[i].trace.empty() && first_seen.insert({r.cell, r.method, r.obstacles}).second) order.push_back(i);
  }
  for (std::size_t i = 0; i < fails->size(); ++i)
    if (!(*fails)[i].trace.empty() && std::find(order.begin(), order.end(), i) == order.end()) order.push_back(i);
  const std::size_t budget = max_clips < 0 ? order.size() : std::min<std::size_t>(order.size(), max_clips);
  for (std::size_t k = 0; k < budget; ++k) (*fails)[order[k]].clip = true;
}

// The PNGs in DIR/figures, sorted.
std::vector<std::string> ListPngs(const std::string& dir) {
  std::vector<std::string> v;
  const fs::path fd = fs::path(dir) / "figures";
  if (fs::is_directory(fd))
    for (const auto& de : fs::directory_iterator(fd))
      if (de.path().extension() == ".png") v.push_back(de.path().string());
  std::sort(v.begin(), v.end());
  return v;
}

// The PNGs of scripts/figures.py (run first when DIR/figures has none), copied beside the page;
// their paths relative to out_dir. A failed script leaves *warning (also on log).
std::vector<std::string> CopyFigures(const ReportRequest& req, const std::string& out_dir, std::ostream& log,
                                     std::string* warning) {
  std::vector<std::string> pngs = ListPngs(req.dir);
  if (pngs.empty() && !req.figures_script.empty() && fs::is_regular_file(req.figures_script)) {
    const std::vector<std::string> argv = {"/usr/bin/python3", req.figures_script, req.dir};
    const cluster::CommandResult run = cluster::RunCommand(argv);  // argv, no shell
    const std::string cmd = "/usr/bin/python3 " + cluster::ShellQuote(req.figures_script) + " " + cluster::ShellQuote(req.dir);
    std::string output = run.out + run.err;
    const int rc = run.status;
    if (rc == 0) {
      pngs = ListPngs(req.dir);
    } else {
      while (!output.empty() && output.back() == '\n') output.pop_back();
      *warning = "figures failed (" + cmd + " exited " + std::to_string(rc) + "): " + output;
      log << "spotsim: warning: report: " << *warning << "\n";
    }
  }
  std::error_code ec;
  if (!pngs.empty()) fs::create_directories(fs::path(out_dir) / "figures", ec);
  std::vector<std::string> figures;
  for (const std::string& p : pngs) {
    const fs::path dst = fs::path(out_dir) / "figures" / fs::path(p).filename();
    fs::copy_file(p, dst, fs::copy_options::overwrite_existing, ec);
    if (!ec) figures.push_back("figures/" + fs::path(p).filename().string());
  }
  return figures;
}

// The top and chase clips of every failure marked for one; a trace that cannot be read or
// clipped loses its mark (a warning on log). 0, or 1 (on err) when a clip cannot be written.
int RenderClips(const ReportRequest& req, const std::string& out_dir, const std::map<std::string, std::string>& cell_ids,
                std::vector<Failure>* fails, std::ostream& log, std::ostream& err) {
  render::Renderer renderer;
  render::RenderOptions ro;
  ro.width_px = req.clip_width_px;
  ro.height_px = req.clip_height_px;
  std::string e;
  for (Failure& f : *fails) {
    if (!f.clip) continue;
    trace::Trace tr;
    trace::TraceError te;
    if (!trace::ReadTrace(f.trace, &tr, &te)) {
      log << "spotsim: warning: " << te.to_string() << " (no clip)\n";
      f.clip = false;
      continue;
    }
    trace::ClipRequest cr;
    cr.last_s = req.clip_last_s;
    cr.fps = req.clip_fps;
    std::vector<double> times;
    if (!trace::ClipTimes(cr, tr.t_end_s(), &times, &e)) {
      f.clip = false;
      continue;
    }
    const std::string stem = TrialStem(f.rec, cell_ids);
    f.top_gif = "clips/" + stem + "-top.gif";
    f.chase_gif = "clips/" + stem + "-chase.gif";
    for (auto [view, rel] : {std::pair{render::View::kTop, f.top_gif}, std::pair{render::View::kChase, f.chase_gif}}) {
      if (trace::WriteClip(tr, times, req.clip_fps, view, ro, &renderer, (fs::path(out_dir) / rel).string(), &e) != 0) {
        err << "spotsim: internal error: " << e << "\n";
        return 1;
      }
    }
    log << "spotsim: report: clips of " << stem << "\n";
  }
  return 0;
}

// Everything the page shows (references into WriteReport's locals).
struct ReportData {
  const ReportRequest& req;
  const LoadedTrials& trials;
  const TableNumbers& tables;
  const std::vector<Failure>& fails;
  const std::vector<std::string>& figures;
  std::string scenario_file, seed, out_dir;
  std::string figures_warning;
  compare::CompareResult comparison;
};

// Head, title and the summary paragraph.
void PageHead(const ReportData& d, std::ostream& h) {
  const bench::TrialRecord& r0 = d.trials.recs[0];
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>SPOT bench report: "
    << Html(r0.scenario) << "</title><style>" << kStyle << kStyle2 << "</style></head><body>\n";
  h << "<h1>Campaign report: " << Html(r0.scenario) << "</h1>\n<p>" << d.trials.recs.size() << " trials from <code>"
    << Html(d.trials.csv_path) << "</code>, " << d.fails.size() << " did not succeed. Scenario file <code>"
    << Html(d.scenario_file) << "</code>, campaign seed " << Html(d.seed) << ".</p>\n";
  if (d.tables.cells.size() > 1 || !d.tables.cells.front().empty()) {
    h << "<p>Sweep cells:";
    for (const std::string& c : d.tables.cells)
      h << " <a href=\"#cell" << Html(IdSuffix(d.tables.cell_ids, c)) << "\">" << Html(c) << "</a>";
    h << "</p>\n";
  }
}

// " (cell NAME)" in a sweep, "" otherwise.
std::string CellTitle(const std::string& cell) { return cell.empty() ? "" : " (cell " + cell + ")"; }

// The data-* attributes naming a table cell's (cell, method, obstacles).
std::string DataAttrs(const std::string& cell, const std::string& m, int c) {
  return " data-cell=\"" + Html(cell) + "\" data-method=\"" + Html(m) + "\" data-obstacles=\"" + std::to_string(c) + "\"";
}

// True when the tables have (cell, method, obstacles).
bool HasCell(const TableNumbers& t, const std::string& cell, const std::string& m, int c) {
  Val v;
  return t.get("I", cell, m, c, "success_pct", &v);
}

// Table I of one cell: success rate with its Wilson interval per method and obstacle count.
void PageTableI(const TableNumbers& t, const std::string& cell, std::ostream& h) {
  const std::string sfx = IdSuffix(t.cell_ids, cell);
  h << "<h2 id=\"table1" << Html(sfx) << "\">Table I: success rate (%)" << Html(CellTitle(cell))
    << "</h2>\n<p>Wilson 95 % score interval in brackets, n trials per cell (errors count as failures).</p>\n"
       "<table id=\"table-i" << Html(sfx) << "\"><tr><th class=\"l\">method</th>";
  for (int c : t.counts) h << "<th>" << c << " obstacles</th>";
  h << "</tr>\n";
  for (const std::string& m : t.methods) {
    if (std::none_of(t.counts.begin(), t.counts.end(), [&](int c) { return HasCell(t, cell, m, c); })) continue;
    h << "<tr><td class=\"l\">" << Html(campaign::MethodLabel(m)) << "</td>";
    for (int c : t.counts) {
      Val s, lo, hi;
      if (t.get("I", cell, m, c, "success_pct", &s) && t.get("I", cell, m, c, "wilson_lo_pct", &lo) &&
          t.get("I", cell, m, c, "wilson_hi_pct", &hi)) {
        h << "<td class=\"t1\"" << DataAttrs(cell, m, c) << ">" << Fmt("%.1f", s.value) << " [" << Fmt("%.1f", lo.value)
          << ", " << Fmt("%.1f", hi.value) << "] n=" << s.n << "</td>";
      } else {
        h << "<td>-</td>";
      }
    }
    h << "</tr>\n";
  }
  h << "</table>\n";
}

// The outcome columns of the breakdown: (csv metric, heading); success is n minus their sum.
const std::vector<std::pair<const char*, const char*>>& BreakdownColumns() {
  static const std::vector<std::pair<const char*, const char*>> kColumns = {
      {"collision_dynamic", "collision dynamic"}, {"collision_static", "collision static"},
      {"collision_ground", "collision ground"},   {"timeout", "timeout"},
      {"out_of_bounds", "out of bounds"},         {"error", "error"}};
  return kColumns;
}

// A failed trial's cause as the gallery groups it (results/SCHEMA.md "Failure causes").
std::string CauseOf(const bench::TrialRecord& r) {
  const std::string c = campaign::FailureCauseText(r);
  return c.empty() ? "unattributed" : c;
}

// The causes in the order the breakdown and the gallery list them, then "unattributed".
const std::vector<std::string>& GalleryCauses() {
  static const std::vector<std::string> kCauses = [] {
    std::vector<std::string> c;
    for (bench::FailureCause cause : bench::kFailureCauses) c.push_back(bench::to_string(cause));
    c.push_back("unattributed");
    return c;
  }();
  return kCauses;
}

// The failure breakdown of one cell: every outcome per method and obstacle count (a row adds up to
// n), then the same failures by cause (they add up to n minus the successes).
void PageBreakdown(const TableNumbers& t, const std::string& cell, std::ostream& h) {
  const std::string sfx = IdSuffix(t.cell_ids, cell);
  h << "<h2 id=\"breakdown" << Html(sfx) << "\">Failure breakdown" << Html(CellTitle(cell)) << "</h2>\n<table id=\"failures"
    << Html(sfx) << "\"><tr><th class=\"l\">method</th><th>obstacles</th><th>n</th><th>success</th>";
  for (const auto& [metric, heading] : BreakdownColumns()) h << "<th>" << heading << "</th>";
  for (const std::string& cause : GalleryCauses()) h << "<th class=\"cause\">cause: " << Html(cause) << "</th>";
  h << "</tr>\n";
  for (const std::string& m : t.methods)
    for (int c : t.counts) {
      Val s, v;
      if (!t.get("I", cell, m, c, "success_pct", &s)) continue;
      h << "<tr class=\"fb\"" << DataAttrs(cell, m, c) << "><td class=\"l\">" << Html(campaign::MethodLabel(m))
        << "</td><td>" << c << "</td><td>" << s.n << "</td><td>" << std::lround(s.value * s.n / 100.0) << "</td>";
      for (const auto& [metric, heading] : BreakdownColumns())
        h << "<td>" << (t.get("failures", cell, m, c, metric, &v) ? std::to_string(std::lround(v.value)) : "-") << "</td>";
      for (const std::string& cause : GalleryCauses())
        h << "<td>" << (t.get("failures", cell, m, c, ("cause_" + cause).c_str(), &v) ? std::to_string(std::lround(v.value)) : "-")
          << "</td>";
      h << "</tr>\n";
    }
  h << "</table>\n";
}

// "max [cap]" of a flown maximum, as `spotsim table` prints it.
std::string Capped(double v, bool has_cap, double cap) { return Fmt("%.2f", v) + (has_cap ? " [" + Fmt("%.2g", cap) + "]" : ""); }

// Table II of one cell, as `spotsim table`: every method and count (n = successes, "-" without
// one), mean / median, the flown maxima over all trials with the method's cap, and the share of
// the cell's failures whose cause is tracking.
void PageTableII(const TableNumbers& t, const std::string& cell, std::ostream& h) {
  const std::string sfx = IdSuffix(t.cell_ids, cell);
  h << "<h2 id=\"table2" << Html(sfx) << "\">Table II: successful trials (mean / median)" << Html(CellTitle(cell))
    << "</h2>\n<p>Flown max: the largest speed and acceleration the loop measured over all trials of the cell "
       "(cap in brackets). Tracking failures: the share of the cell's failures whose cause is tracking.</p>\n"
       "<table id=\"table-ii"
    << Html(sfx)
    << "\"><tr><th class=\"l\">method</th><th>obstacles</th><th>n</th><th>length (m)</th><th>replans</th>"
       "<th>backups</th><th>time (s)</th><th>flown max speed (m/s)</th><th>flown max accel. (m/s&sup2;)</th>"
       "<th>tracking failures</th></tr>\n";
  for (const std::string& m : t.methods)
    for (int c : t.counts) {
      Val s, a, b;
      if (!t.get("I", cell, m, c, "success_pct", &s)) continue;
      const bool any = t.get("II", cell, m, c, "length_m_mean", &a);
      h << "<tr class=\"t2\"" << DataAttrs(cell, m, c) << "><td class=\"l\">" << Html(campaign::MethodLabel(m))
        << "</td><td>" << c << "</td><td>" << (any ? a.n : 0) << "</td>";
      for (const char* k : {"length_m", "replans", "backups", "time_s"}) {
        const char* fmt = std::string(k) == "length_m" || std::string(k) == "time_s" ? "%.2f" : "%.1f";
        if (any && t.get("II", cell, m, c, (std::string(k) + "_mean").c_str(), &a) &&
            t.get("II", cell, m, c, (std::string(k) + "_median").c_str(), &b))
          h << "<td>" << Fmt(fmt, a.value) << " / " << Fmt(fmt, b.value) << "</td>";
        else
          h << "<td>-</td>";
      }
      Val speed, accel, cap_speed, cap_accel;
      t.get("flown", cell, m, c, "max_speed_mps", &speed);
      t.get("flown", cell, m, c, "max_accel_mps2", &accel);
      const bool has_cap = t.get("flown", cell, m, c, "cap_speed_mps", &cap_speed) &&
                           t.get("flown", cell, m, c, "cap_accel_mps2", &cap_accel);
      Val share;
      const bool any_failure = t.get("failures", cell, m, c, "tracking_share", &share);
      h << "<td>" << Capped(speed.value, has_cap, cap_speed.value) << "</td><td>"
        << Capped(accel.value, has_cap, cap_accel.value) << "</td><td>"
        << (any_failure ? Fmt("%.0f %%", 100.0 * share.value) : std::string("-"))
        << "</td></tr>\n";
    }
  h << "</table>\n";
}

// The gallery id of a failed trial's entry.
std::string FailId(const TableNumbers& t, const bench::TrialRecord& r) { return "fail-" + TrialStem(r, t.cell_ids); }

// The paired comparison (spot::compare): the reference against every other method, per cell and
// count, each discordant trial linked to the gallery entry of the method that failed it.
void PageComparison(const ReportData& d, std::ostream& h) {
  h << "<h2 id=\"comparison\">Paired comparison</h2>\n";
  if (d.comparison.comparisons.empty()) {
    h << "<p>One method: nothing to compare.</p>\n";
    return;
  }
  h << "<p>" << Html(compare::MethodStatement()) << "</p>\n<table id=\"compare\"><tr><th class=\"l\">cell</th>"
       "<th>obstacles</th><th class=\"l\">A</th><th class=\"l\">B</th><th>n</th><th>A ok</th><th>B ok</th>"
       "<th>A only (b)</th><th>B only (c)</th><th>A - B [95 % CI] (%)</th><th>p</th><th>p Holm</th>"
       "<th class=\"l\">discordant trials (A &rarr; B)</th></tr>\n";
  std::set<std::string> gallery;
  for (const Failure& f : d.fails) gallery.insert(FailId(d.tables, f.rec));
  for (const compare::Comparison& c : d.comparison.comparisons) {
    h << "<tr class=\"cmp\"" << DataAttrs(c.cell, c.b, c.obstacles) << "><td class=\"l\">" << Html(c.cell.empty() ? "-" : c.cell)
      << "</td><td>" << c.obstacles << "</td><td class=\"l\">" << Html(c.a) << "</td><td class=\"l\">" << Html(c.b)
      << "</td><td>" << c.n << "</td><td>" << c.success_a << "</td><td>" << c.success_b << "</td><td>" << c.only_a
      << "</td><td>" << c.only_b << "</td><td>" << Fmt("%.1f", 100 * c.difference) << " ["
      << Fmt("%.1f", 100 * c.difference_ci.lo) << ", " << Fmt("%.1f", 100 * c.difference_ci.hi) << "]</td><td>"
      << Fmt("%.4g", c.p) << "</td><td>" << Fmt("%.4g", c.p_holm) << "</td><td class=\"l\">";
    bool first = true;
    for (const compare::DiscordantTrial& t : c.discordant) {
      h << (first ? "" : ", ") << t.trial << " (";
      first = false;
      for (int side = 0; side < 2; ++side) {
        const std::string& method = side ? c.b : c.a;
        const std::string& outcome = side ? t.outcome_b : t.outcome_a;
        if (side) h << " &rarr; ";
        bench::TrialRecord r;
        r.cell = c.cell;
        r.method = method;
        r.obstacles = c.obstacles;
        r.trial = t.trial;
        const std::string id = FailId(d.tables, r);
        if (gallery.count(id)) h << "<a class=\"disc\" href=\"#" << Html(id) << "\">" << Html(outcome) << "</a>";
        else h << Html(outcome);
      }
      h << ")";
    }
    h << (c.discordant.empty() ? "-" : "") << "</td></tr>\n";
  }
  h << "</table>\n<p>The whole comparison with the metrics where both succeed: <code>" << Html(d.req.spotsim)
    << " compare " << Html(d.req.dir) << "</code>.</p>\n";
}

// The figures copied beside the page (full width, each a link to itself), or how to make them.
void PageFigures(const ReportData& d, std::ostream& h) {
  h << "<h2 id=\"figures\">Figures</h2>\n";
  if (!d.figures_warning.empty()) h << "<p class=\"warning\"><strong>Warning:</strong> " << Html(d.figures_warning) << "</p>\n";
  if (d.figures.empty()) h << "<p>No figures (run <code>scripts/figures.py " << Html(d.req.dir) << "</code>).</p>\n";
  const bool sweep = d.tables.cells.size() > 1 || !d.tables.cells.front().empty();
  for (const std::string& f : d.figures) {
    const bool all_cells = fs::path(f).stem() == "sensitivity";
    h << "<figure><a href=\"" << Html(f) << "\"><img class=\"figure\" src=\"" << Html(f) << "\" alt=\"" << Html(f)
      << "\"></a><figcaption>" << Html(fs::path(f).filename().string());
    if (sweep) h << (all_cells ? ": every cell" : ": cell " + Html(d.tables.cells.front()));
    h << "</figcaption></figure>\n";
  }
}

// The trace link and, for a failure without clips, the commands that make them; without a
// trace, the command that retraces the trial.
void PageFailureTrace(const ReportData& d, const Failure& f, const std::string& stem, std::ostream& h) {
  const ReportRequest& req = d.req;
  if (f.trace.empty()) {
    h << "<p>No trace; retrace this trial with"
      << (f.rec.cell.empty() ? std::string() : " (it flies trial " + std::to_string(f.rec.trial) +
                                                   " of every cell; this one's trace is under traces/" +
                                                   Html(d.tables.cell_ids.at(f.rec.cell)) + "/)")
      << ":</p><pre class=\"cmd retrace\">"
      << Html(RetraceCommand(req.spotsim, d.scenario_file, f.rec.method, f.rec.obstacles, f.rec.trial, d.seed,
                             "retrace/" + stem))
      << "</pre>\n";
    return;
  }
  std::error_code ec;
  const std::string rel = fs::relative(fs::absolute(f.trace), fs::absolute(d.out_dir), ec).string();
  h << "<p>Trace: <a class=\"trace\" href=\"" << Html(rel) << "\">" << Html(f.trace) << "</a></p>\n";
  if (f.clip) return;
  h << "<p>Clips not rendered (--max-clips); make them with:</p><pre class=\"cmd\">" << Html(req.spotsim)
    << " render --trace " << Html(f.trace) << " --clip " << Html(stem) << "-top.gif --last "
    << Fmt("%g", req.clip_last_s) << " --view top\n" << Html(req.spotsim) << " render --trace " << Html(f.trace)
    << " --clip " << Html(stem) << "-chase.gif --last " << Fmt("%g", req.clip_last_s) << " --view chase</pre>\n";
}

// One failed trial: heading with cell, outcome and message, clips, its trials.csv row folded
// below, trace or retrace command.
void PageFailure(const ReportData& d, const Failure& f, std::ostream& h) {
  const CsvTable& csv = d.trials.csv;
  const std::string stem = TrialStem(f.rec, d.tables.cell_ids);
  h << "<div class=\"fail\" id=\"" << Html(FailId(d.tables, f.rec)) << "\"><h4>"
    << Html(campaign::MethodLabel(f.rec.method)) << ", " << f.rec.obstacles << " obstacles, trial " << f.rec.trial
    << Html(CellTitle(f.rec.cell)) << ": " << Html(csv.rows[f.row][static_cast<std::size_t>(csv.column("outcome"))]);
  if (f.rec.outcome == bench::Outcome::kCollision)
    h << " (" << Html(csv.rows[f.row][static_cast<std::size_t>(csv.column("collision_with"))]) << ")";
  h << ", cause " << Html(CauseOf(f.rec));
  if (!f.rec.message.empty()) h << " <span class=\"msg\">&mdash; " << Html(f.rec.message) << "</span>";
  h << "</h4>\n";
  if (f.clip) {
    const int w = d.req.clip_width_px, ht = d.req.clip_height_px;
    h << "<img src=\"" << f.top_gif << "\" alt=\"top view\" width=\"" << w << "\" height=\"" << ht << "\"><img src=\""
      << f.chase_gif << "\" alt=\"chase view\" width=\"" << w << "\" height=\"" << ht << "\">\n";
  }
  h << "<details><summary>trials.csv row</summary><div class=\"rowwrap\"><table class=\"row\"><tr>";
  for (const std::string& c : csv.header) h << "<th>" << Html(c) << "</th>";
  h << "</tr><tr>";
  for (const std::string& c : csv.rows[f.row]) h << "<td>" << Html(c) << "</td>";
  h << "</tr></table></div></details>\n";
  PageFailureTrace(d, f, stem, h);
  h << "</div>\n";
}

// The gallery of failed trials, per cell and cause, with the legend of the clips.
void PageGallery(const ReportData& d, std::ostream& h) {
  h << "<h2 id=\"gallery\">Failed trials</h2>\n<p class=\"legend\">Clips: the last " << Fmt("%g", d.req.clip_last_s)
    << " s at " << Fmt("%g", d.req.clip_fps) << " fps. The bar at the bottom is the whole trial, coloured by the "
       "planner mode:<span style=\"background:#3366cc\"></span>Initial<span style=\"background:#33a64d\"></span>"
       "Incremental<span style=\"background:#f28c0d\"></span>Backup<span style=\"background:#404040\"></span>hover "
       "(grey after now, black cursor at now, red: the collision instant). The red ring marks the contact point.</p>\n";
  // Per cell (in the order of the rows), the failures grouped by their cause (issue 23).
  std::vector<std::string> cells;
  for (const Failure& f : d.fails)
    if (std::find(cells.begin(), cells.end(), f.rec.cell) == cells.end()) cells.push_back(f.rec.cell);
  for (const std::string& cell : cells) {
    if (!cell.empty())
      h << "<h3 class=\"gallery-cell\" id=\"gallery" << Html(IdSuffix(d.tables.cell_ids, cell)) << "\">Cell "
        << Html(cell) << "</h3>\n";
    for (const std::string& cause : GalleryCauses()) {
      bool heading = false;
      for (const Failure& f : d.fails) {
        if (f.rec.cell != cell || CauseOf(f.rec) != cause) continue;
        if (!heading)
          h << "<h4 class=\"gallery-cause\" id=\"cause" << Html(IdSuffix(d.tables.cell_ids, cell)) << "-" << Html(cause)
            << "\">Cause: " << Html(cause) << "</h4>\n";
        heading = true;
        PageFailure(d, f, h);
      }
    }
  }
  if (d.fails.empty()) h << "<p>Every trial succeeded.</p>\n";
}

// index.html, section by section: per cell its three tables, then the comparison, the figures
// and the gallery.
std::string RenderPage(const ReportData& d) {
  std::ostringstream h;
  PageHead(d, h);
  for (const std::string& cell : d.tables.cells) {
    if (!cell.empty())
      h << "<h2 class=\"cell\" id=\"cell" << Html(IdSuffix(d.tables.cell_ids, cell)) << "\">Cell " << Html(cell)
        << "</h2>\n";
    PageTableI(d.tables, cell, h);
    PageBreakdown(d.tables, cell, h);
    PageTableII(d.tables, cell, h);
  }
  PageComparison(d, h);
  PageFigures(d, h);
  PageGallery(d, h);
  h << "</body></html>\n";
  return h.str();
}

// Write text to path through path.tmp and a rename. 0, or 1 (on err).
int WriteFileViaRename(const std::string& path, const std::string& text, std::ostream& err) {
  {
    std::ofstream o(path + ".tmp", std::ios::binary);
    o << text;
    if (!o) {
      err << "spotsim: internal error: cannot write " << path << "\n";
      return 1;
    }
  }
  std::error_code ec;
  fs::rename(path + ".tmp", path, ec);
  if (ec) {
    err << "spotsim: internal error: " << path << ": " << ec.message() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int WriteReport(const ReportRequest& req, std::ostream& log, std::ostream& err) {
  // Checks first: nothing is written on bad input.
  if (req.dir.empty()) {
    err << "spotsim: error: report: a campaign folder is required\n";
    return 2;
  }
  LoadedTrials trials;
  if (const int rc = LoadTrials(req.dir, &trials, err)) return rc;
  if (req.clip_width_px < 16 || req.clip_height_px < 16 || !(req.clip_fps > 0) || !(req.clip_last_s > 0)) {
    err << "spotsim: error: report: bad clip size, rate or length\n";
    return 2;
  }
  const std::string out_dir = req.out_dir.empty() ? (fs::path(req.dir) / "report").string() : req.out_dir;
  std::string scenario_file, seed;
  ReadProvenance(req.dir, trials.recs[0], &scenario_file, &seed);
  TableNumbers tables;
  if (const int rc = LoadTableNumbers(trials.recs, req.method_caps, &tables, err)) return rc;
  std::vector<Failure> fails = ListFailures(req.dir, trials.recs, tables.methods, tables.cells);
  ChooseClips(req.max_clips, &fails);

  // Write: the figures and clips, then the page.
  std::error_code ec;
  fs::create_directories(fs::path(out_dir) / "clips", ec);
  if (ec) {
    err << "spotsim: error: cannot create " << out_dir << ": " << ec.message() << "\n";
    return 2;
  }
  std::string figures_warning;
  const std::vector<std::string> figures = CopyFigures(req, out_dir, log, &figures_warning);
  if (const int rc = RenderClips(req, out_dir, tables.cell_ids, &fails, log, err)) return rc;
  const ReportData page{req,  trials,        tables, fails, figures, scenario_file, seed, out_dir, figures_warning,
                        compare::CompareMethods(trials.recs, req.compare_reference)};
  const std::string index = (fs::path(out_dir) / "index.html").string();
  if (const int rc = WriteFileViaRename(index, RenderPage(page), err)) return rc;
  log << "spotsim: report: wrote " << index << " (" << fails.size() << " failed trials)\n";
  return 0;
}

}  // namespace spot::report
