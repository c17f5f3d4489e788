// spotsim front end. Every check on user input happens before the first byte is written to
// --out, so that a typo never leaves a half-made result folder behind (exit 2).
#include "spot/cli/spotsim.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "spot/campaign/build_info.hpp"
#include "spot/campaign/csv.hpp"
#include "spot/campaign/merge.hpp"
#include "spot/campaign/meta.hpp"
#include "spot/campaign/tables.hpp"
#include "spot/cli/render_command.hpp"
#include "spot/cluster/cluster_command.hpp"
#include "spot/scenario/scenario_io.hpp"
#ifdef SPOT_HAVE_REPORT
#include "spot/report/report.hpp"
#endif

namespace spot::cli {

namespace {

std::vector<std::string> SplitComma(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, ',')) out.push_back(part);
  return out;
}

bool ParseNonNegativeInt(const std::string& s, long long max, long long* out) {
  if (s.empty() || s.size() > 18) return false;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
  }
  *out = std::stoll(s);
  return *out <= max;
}

std::string FlagError(const std::string& msg) { return "spotsim: error: " + msg; }

std::string Position(const scenario::SourceMark& m) {
  if (m.file.empty() || m.line <= 0) return "spotsim: error: ";
  return m.file + ":" + std::to_string(m.line) + ":" + std::to_string(m.column) + ": error: ";
}

// "" when valid; else `FILE:LINE:COL: error: ...` (or `error: ...` without a mark).
std::string CheckMethod(const CliHooks& hooks, const scenario::MethodSpec& m) {
  if (hooks.check_method) return hooks.check_method(m);
  const std::string at = m.mark.file.empty() ? "error: " : Position(m.mark);
  for (const std::string& n : hooks.method_names) {
    if (n == m.name) return m.options.empty() ? "" : at + "method '" + m.name + "' takes no options";
  }
  std::string msg = "unknown method '" + m.name + "'";
  const std::string s = scenario::SuggestClosest(m.name, hooks.method_names);
  if (!s.empty()) msg += "; did you mean '" + s + "'?";
  std::string list;
  for (const std::string& n : hooks.method_names) list += (list.empty() ? "" : ", ") + n;
  return at + msg + " (known: " + list + ")";
}

// Insert the key path after the position when the message is about the method's own mark, so
// that `FILE:L:C: error: campaign.methods[1]: unknown method ...` names the entry.
std::string WithKeyPath(const std::string& message, const scenario::MethodSpec& m, const std::string& key) {
  const std::string at = m.mark.file.empty() ? "error: " : Position(m.mark);
  if (message.rfind(at, 0) == 0) return at + key + ": " + message.substr(at.size());
  return message;
}

// Load a scenario file and check its methods; print every error. True when valid.
bool LoadAndCheck(const std::string& file, const CliHooks& hooks, scenario::ScenarioSpec* spec) {
  scenario::LoadResult r = scenario::LoadScenarioFile(file);
  bool ok = r.ok();
  for (const scenario::Diagnostic& d : r.errors) std::cerr << scenario::FormatDiagnostic(d) << "\n";
  for (std::size_t i = 0; i < r.spec.campaign.methods.size(); ++i) {
    const scenario::MethodSpec& m = r.spec.campaign.methods[i];
    const std::string e = CheckMethod(hooks, m);
    if (!e.empty()) {
      std::cerr << WithKeyPath(e, m, "campaign.methods[" + std::to_string(i) + "]") << "\n";
      ok = false;
    }
  }
  *spec = std::move(r.spec);
  return ok;
}

struct RunFlags {
  std::string scenario_file, methods, obstacles, trials, seed, jobs = "1", out, shard = "0/1",
                                                              progress = "auto", watchdog;
  bool resume = false, trace = false, no_isolate = false, force_config = false;
  // `--trace [all|failures]`: the value as typed ("" when given alone = all).
  std::string trace_mode;
};

// Load the scenario and apply the campaign flags (--method, --obstacles, --trials, --seed) over
// the file's campaign; shared by `run` and `submit`. File errors are printed, flag errors appended.
bool ResolveCampaign(const RunFlags& f, const CliHooks& hooks, scenario::ScenarioSpec* spec_out,
                     std::vector<std::string>* errors_out) {
  std::vector<std::string>& errors = *errors_out;
  scenario::ScenarioSpec& spec = *spec_out;
  long long v = 0;
  const bool file_ok = LoadAndCheck(f.scenario_file, hooks, &spec);
  // Flags override the file's campaign.
  if (!f.methods.empty()) {
    std::vector<scenario::MethodSpec> chosen;
    for (const std::string& name : SplitComma(f.methods)) {
      scenario::MethodSpec m;
      m.name = name;
      for (const scenario::MethodSpec& fm : spec.campaign.methods) {
        if (fm.name == name) m = fm;  // keep the file's options for that method
      }
      std::string me = name.empty() ? "error: empty method name" : CheckMethod(hooks, m);
      if (me.rfind("error: ", 0) == 0) me = "spotsim: error: --method: " + me.substr(7);
      if (!me.empty()) errors.push_back(me);
      chosen.push_back(m);
    }
    spec.campaign.methods = chosen;
  }
  if (!f.obstacles.empty()) {
    std::vector<int> counts;
    for (const std::string& c : SplitComma(f.obstacles)) {
      if (!ParseNonNegativeInt(c, 100000, &v)) {
        errors.push_back(FlagError("--obstacles '" + c + "': expected a count from 0 to 100000"));
      } else if (std::find(counts.begin(), counts.end(), static_cast<int>(v)) != counts.end()) {
        errors.push_back(FlagError("--obstacles: count " + c + " is given twice"));
      } else {
        counts.push_back(static_cast<int>(v));
      }
    }
    spec.obstacles.counts = counts;
  }
  if (!f.trials.empty()) {
    if (!ParseNonNegativeInt(f.trials, 1000000, &v) || v < 1) {
      errors.push_back(FlagError("--trials '" + f.trials + "': expected an integer from 1 to 1000000"));
    } else {
      spec.campaign.trials = static_cast<int>(v);
    }
  }
  if (!f.seed.empty()) {
    bool digits = !f.seed.empty() && f.seed.size() <= 20 &&
                  std::all_of(f.seed.begin(), f.seed.end(), [](char c) { return c >= '0' && c <= '9'; });
    errno = 0;
    const unsigned long long s = digits ? std::strtoull(f.seed.c_str(), nullptr, 10) : 0;
    if (!digits || errno == ERANGE) errors.push_back(FlagError("--seed '" + f.seed + "': expected an unsigned 64-bit integer"));
    else spec.campaign.seed = s;
  }
  return file_ok;
}

int Run(const RunFlags& f, const CliHooks& hooks, const std::vector<std::string>& argv) {
  std::vector<std::string> errors;
  campaign::RunOptions o;
  o.argv = argv;
  o.resume = f.resume;
  o.force_config = f.force_config;
  o.trace = f.trace;
  if (f.trace && !f.trace_mode.empty() && f.trace_mode != "all") {
    if (f.trace_mode == "failures") o.trace_failures_only = true;
    else errors.push_back(FlagError("--trace '" + f.trace_mode + "': expected all or failures"));
  }
  o.isolate = !f.no_isolate;
  long long v = 0;
  if (!ParseNonNegativeInt(f.jobs, 4096, &v) || v < 1) {
    errors.push_back(FlagError("--jobs '" + f.jobs + "': expected an integer from 1 to 4096"));
  } else {
    o.jobs = static_cast<int>(v);
  }
  std::string e;
  if (!campaign::ParseShard(f.shard, &o.shard, &e)) errors.push_back(FlagError(e));
  if (f.progress == "auto") o.progress = campaign::ProgressMode::kAuto;
  else if (f.progress == "always") o.progress = campaign::ProgressMode::kAlways;
  else if (f.progress == "never") o.progress = campaign::ProgressMode::kNever;
  else errors.push_back(FlagError("--progress '" + f.progress + "': expected auto, always or never"));
  if (!f.watchdog.empty()) {
    char* end = nullptr;
    const double w = std::strtod(f.watchdog.c_str(), &end);
    if (*end != '\0' || !(w >= 0)) errors.push_back(FlagError("--watchdog-s '" + f.watchdog + "': expected seconds >= 0"));
    else o.watchdog_s = w;
  }
  scenario::ScenarioSpec spec;
  const bool file_ok = ResolveCampaign(f, hooks, &spec, &errors);
  // Never a committed folder by default: results/ changes only when named with --out.
  o.out_dir = f.out.empty() ? "out/" + spec.name : f.out;
  for (const std::string& m : errors) std::cerr << m << "\n";
  if (!file_ok || !errors.empty()) return kExitBadInput;
  if (hooks.parse_only) return kExitOk;
  campaign::PreparedCampaign prepared;
  if (!campaign::PrepareCampaign(spec, o, &prepared, &errors)) {
    for (const std::string& m : errors) std::cerr << m << "\n";
    return kExitBadInput;
  }
  if (!hooks.run_trial) {
    std::cerr << "spotsim: error: this binary has no trial function (the closed loop is not built)\n";
    return kExitInternal;
  }
  if (prepared.torn_tail_bytes > 0) {
    std::cerr << "spotsim: note: dropping a torn last line (" << prepared.torn_tail_bytes << " bytes) of "
              << o.out_dir << "/trials.csv\n";
  }
  campaign::RunSummary summary;
  if (!campaign::ExecuteCampaign(prepared, hooks.run_trial, &summary, &e)) {
    std::cerr << "spotsim: internal error: " << e << "\n";
    return kExitInternal;
  }
  if (o.progress != campaign::ProgressMode::kNever) {
    std::fprintf(stderr, "spotsim: %d trials run (%d success, %d errors), %d resumed, %.1f s -> %s/trials.csv\n",
                 summary.ran, summary.success, summary.errors, summary.skipped, summary.wall_s, o.out_dir.c_str());
  }
  return kExitOk;
}

int Table(const std::string& dir, const std::string& format, const CliHooks& hooks) {
  campaign::TableFormat tf;
  if (!campaign::ParseTableFormat(format, &tf)) {
    std::cerr << FlagError("--format '" + format + "': expected md, latex or csv") << "\n";
    return kExitBadInput;
  }
  std::vector<bench::TrialRecord> rows;
  std::string e;
  long torn = 0;
  if (!campaign::ReadTrialsCsv(dir + "/trials.csv", &rows, &e, &torn)) {
    std::cerr << (e.find("error:") == std::string::npos ? FlagError(e) : e) << "\n";
    return kExitBadInput;
  }
  if (torn > 0) std::cerr << "spotsim: warning: " << dir << "/trials.csv ends in a torn row (ignored)\n";
  std::cout << campaign::RenderTables(rows, tf, hooks.method_caps);
  return kExitOk;
}

int Validate(const std::vector<std::string>& files, const CliHooks& hooks) {
  bool all_ok = true;
  for (const std::string& f : files) {
    scenario::ScenarioSpec spec;
    bool ok = LoadAndCheck(f, hooks, &spec);
    std::vector<std::string> world_errors;
    if (ok && !campaign::CheckWorlds(spec, campaign::PlanCampaign(spec), &world_errors)) {
      for (const std::string& m : world_errors) std::cerr << m << "\n";
      ok = false;
    }
    if (ok) {
      std::size_t trials = spec.campaign.methods.size() * spec.obstacles.counts.size() *
                           static_cast<std::size_t>(spec.campaign.trials) *
                           std::max<std::size_t>(1, spec.campaign.cells.size());
      std::cout << f << ": ok (scenario '" << spec.name << "', " << trials << " trials)\n";
    } else {
      all_ok = false;
    }
  }
  return all_ok ? kExitOk : kExitBadInput;
}

}  // namespace

int SpotsimMain(int argc, char** argv, const CliHooks& hooks) {
  CLI::App app{"spotsim: batch benchmark of UAV planners among moving obstacles (SPOT, ICRA 2026)", "spotsim"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("spotsim ") + campaign::BuildGitRevision() +
                                        (campaign::BuildGitDirty() ? " (dirty: built with uncommitted changes)" : "") +
                                        "\ncompiler " + campaign::CompilerVersion());
  std::vector<std::string> all_args(argv, argv + argc);

  RunFlags rf;
  CLI::App* run = app.add_subcommand("run", "run a campaign (methods x obstacle counts x trials)");
  run->add_option("--scenario", rf.scenario_file, "scenario/campaign YAML file")->required();
  run->add_option("--method", rf.methods, "methods to run, comma-separated (overrides the file)");
  run->add_option("--obstacles", rf.obstacles, "obstacle counts, comma-separated (overrides the file)");
  run->add_option("--trials", rf.trials, "trials per cell (overrides the file)");
  run->add_option("--seed", rf.seed, "campaign seed (overrides the file)");
  run->add_option("--jobs", rf.jobs, "trials run in parallel, each in its own process (default 1)");
  run->add_option("--out", rf.out, "output folder (default out/<scenario name>)");
  run->add_flag("--resume", rf.resume, "continue the campaign in --out, skipping the trials already there");
  run->add_flag("--force-config", rf.force_config,
                "with --resume: continue even if the scenario, seed or method options differ from DIR/meta.json");
  run->add_option("--shard", rf.shard, "I/N: run only the trials with index I mod N (0-based)");
  CLI::Option* trace_opt =
      run->add_option("--trace", rf.trace_mode,
                      "[all|failures] write DIR/traces/<method>-<obstacles>-<trial>.jsonl (alone: all; "
                      "failures: keep only the traces of trials that did not succeed)")
          ->expected(0, 1);
  run->add_option("--progress", rf.progress, "auto|always|never (progress on stderr)");
  run->add_option("--watchdog-s", rf.watchdog,
                  "per-trial wall-time limit before the trial process is killed (default 60 + 20 x time_limit_s; 0: off)");
  run->add_flag("--no-isolate", rf.no_isolate, "run trials in this process (debugging; a crash ends the campaign)");

  std::vector<std::string> merge_dirs;
  std::string merge_out;
  CLI::App* merge = app.add_subcommand("merge", "join the trials.csv of shard runs");
  merge->add_option("dirs", merge_dirs, "result folders")->required();
  merge->add_option("--out", merge_out, "output folder")->required();

  std::string table_dir, table_format = "md";
  CLI::App* table = app.add_subcommand("table", "print Table I (success) and Table II (ablation)");
  table->add_option("dir", table_dir, "result folder")->required();
  table->add_option("--format", table_format, "md|latex|csv");

  std::vector<std::string> validate_files;
  CLI::App* validate = app.add_subcommand("validate", "check scenario files (exit 2 on any error)");
  validate->add_option("files", validate_files, "scenario files")->required();

  int render_rc = kExitOk;
  CLI::App* render = AddRenderCommand(app, &render_rc);  // spotsim render (render_command.cpp)

  // spotsim report (bench/report).
  std::string report_dir, report_out;
  int report_max_clips = -1;
  CLI::App* report = app.add_subcommand("report", "write a static HTML page of a campaign (tables, figures, failure gallery)");
  report->add_option("dir", report_dir, "result folder (with trials.csv)")->required();
  report->add_option("--out", report_out, "output folder (default DIR/report)");
  report->add_option("--max-clips", report_max_clips,
                     "render clips for at most N failed trials (first failure of each method and obstacle count "
                     "first); the rest get the command that makes them (default: all)");
  // spotsim submit / status (bench/cluster), resolving the campaign flags exactly as `run` does.
  auto resolve = [&hooks](const cluster::CampaignFlags& c, scenario::ScenarioSpec* spec) {
    RunFlags f;
    f.scenario_file = c.scenario_file, f.methods = c.methods, f.obstacles = c.obstacles, f.trials = c.trials,
    f.seed = c.seed;
    std::vector<std::string> errors;
    const bool ok = ResolveCampaign(f, hooks, spec, &errors);
    for (const std::string& m : errors) std::cerr << m << "\n";
    return ok && errors.empty();
  };
  int cluster_rc = kExitOk;
  CLI::App* submit = cluster::AddSubmitCommand(app, resolve, all_args, &cluster_rc);
  CLI::App* status = cluster::AddStatusCommand(app, resolve, &cluster_rc);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "spotsim: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  if (hooks.parse_only && !run->parsed()) return kExitOk;
  try {
    if (run->parsed()) {
      rf.trace = trace_opt->count() > 0;
      return Run(rf, hooks, all_args);
    }
    if (merge->parsed()) {
      int rows = 0;
      std::string error;
      const int rc = campaign::MergeResults(merge_dirs, merge_out, &rows, &error);
      if (rc != 0) std::cerr << error << "\n";
      else std::cerr << "spotsim: merged " << rows << " rows into " << merge_out << "/trials.csv\n";
      return rc;
    }
    if (table->parsed()) return Table(table_dir, table_format, hooks);
    if (validate->parsed()) return Validate(validate_files, hooks);
    if (render->parsed()) return render_rc;
    if (report->parsed()) {
#ifdef SPOT_HAVE_REPORT
      report::ReportRequest rq;
      rq.dir = report_dir;
      rq.out_dir = report_out;
      rq.max_clips = report_max_clips;
      rq.figures_script = std::string(SPOT_SOURCE_DIR) + "/scripts/figures.py";
      if (report_max_clips < -1) {
        std::cerr << FlagError("--max-clips must be >= 0") << "\n";
        return kExitBadInput;
      }
      return report::WriteReport(rq, std::cerr, std::cerr);
#else
      std::cerr << FlagError("this spotsim was built without the report (needs the renderer)") << "\n";
      return kExitInternal;
#endif
    }
    if (submit->parsed() || status->parsed()) return cluster_rc;
  } catch (const std::exception& ex) {
    std::cerr << "spotsim: internal error: " << ex.what() << "\n";
    return kExitInternal;
  }
  return kExitBadInput;
}

}  // namespace spot::cli
