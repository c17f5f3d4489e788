// spotsim front end. Every check on user input happens before the first byte is written to
// --out, so that a typo never leaves a half-made result folder behind (exit 2).
#include "spot/cli/spotsim.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <tuple>

#include "spot/campaign/build_info.hpp"
#include "spot/campaign/csv.hpp"
#include "spot/campaign/merge.hpp"
#include "spot/campaign/meta.hpp"
#include "spot/campaign/output_lock.hpp"
#include "spot/campaign/tables.hpp"
#include "spot/cli/methods_listing.hpp"
#include "spot/compare/compare_command.hpp"
#include "spot/results_db/export_command.hpp"
#include "spot/cli/render_command.hpp"
#include "spot/process/process_method.hpp"
#include "spot/cluster/cluster_command.hpp"
#include "spot/scenario/fields.hpp"
#include "spot/scenario/scenario_io.hpp"
#ifdef SPOT_HAVE_REPORT
#include "spot/report/report.hpp"
#endif

namespace spot::cli {

namespace {

// The one place where the CLI prints a problem (spot/diagnostic/diagnostic.hpp formats it).
void Print(const Diagnostic& d) { std::cerr << FormatDiagnostic(d) << "\n"; }
void Print(const std::vector<Diagnostic>& ds) {
  for (const Diagnostic& d : ds) Print(d);
}
// Library messages that are still whole lines of text (bench/campaign's runner and csv reader).
void PrintLines(const std::vector<std::string>& lines) {
  for (const std::string& l : lines) std::cerr << l << "\n";
}

std::string Join(const std::vector<std::string>& v, const char* sep) {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

// nullopt when valid; else the problem at the method's mark (no mark: a --method flag).
std::optional<Diagnostic> CheckMethod(const CliHooks& hooks, const scenario::MethodSpec& m) {
  if (hooks.check_method) return hooks.check_method(m);
  for (const std::string& n : hooks.method_names) {
    if (n == m.name) {
      if (m.options.empty()) return std::nullopt;
      return Diagnostic{m.mark, "", "method '" + m.name + "' takes no options"};
    }
  }
  std::string msg = "unknown method '" + m.name + "'";
  const std::string s = scenario::SuggestClosest(m.name, hooks.method_names);
  if (!s.empty()) msg += "; did you mean '" + s + "'?";
  return Diagnostic{m.mark, "", msg + " (known: " + Join(hooks.method_names, ", ") + ")"};
}

// Record every method's resolved options (meta.json `resolved_options`); specs must be valid.
// A plugin method (or a variant of one) also records its plugin's path and file hash.
void ResolveMethods(const CliHooks& hooks, scenario::ScenarioSpec* spec) {
  for (scenario::MethodSpec& m : spec->campaign.methods) {
    if (hooks.resolve_method) m.resolved = hooks.resolve_method(m);
    const auto p = hooks.method_plugins.find(m.base.empty() ? m.name : m.base);
    if (p != hooks.method_plugins.end()) std::tie(m.plugin_path, m.plugin_hash) = p->second;
  }
}

// Load plugins through the hooks (`--plugin`, `campaign.plugins`); each refusal appended to
// *errors under `key_path`. True when every one loaded.
bool LoadPlugins(const CliHooks& hooks, const std::vector<std::string>& paths, const std::string& key_path,
                 std::vector<Diagnostic>* errors) {
  if (paths.empty()) return true;
  if (!hooks.load_plugins) {
    errors->push_back(FlagDiagnostic(key_path, "this binary cannot load plugins"));
    return false;
  }
  std::vector<std::string> why;
  const bool ok = hooks.load_plugins(paths, &why);
  for (std::string& w : why) errors->push_back(FlagDiagnostic(key_path, std::move(w)));
  return ok;
}

// Load a scenario file and check its methods; print every problem. True when valid.
bool LoadAndCheck(const std::string& file, const CliHooks& hooks, scenario::ScenarioSpec* spec) {
  scenario::LoadResult r = scenario::LoadScenarioFile(file);
  bool ok = r.ok();
  Print(r.errors);
  // The file's plugins before its methods are checked (they may name the plugins' methods).
  const scenario::CampaignSpec& c = r.spec.campaign;
  for (std::size_t i = 0; i < c.plugins.size() && i < c.plugin_marks.size(); ++i) {
    std::vector<Diagnostic> errors;
    if (!LoadPlugins(hooks, {c.plugins[i]}, "campaign.plugins[" + std::to_string(i) + "]", &errors)) {
      for (Diagnostic& d : errors) d.mark = c.plugin_marks[i];
      Print(errors);
      ok = false;
    }
  }
  if (!ok && !c.plugins.empty()) return false;  // its methods would only be unknown
  for (scenario::MethodSpec& m : r.spec.campaign.methods) process::MakeProcessVariant(&m);
  if (r.spec.campaign.methods_default) {
    for (const std::string& name : hooks.default_methods) {
      scenario::MethodSpec m;
      m.name = name;
      m.mark = r.spec.campaign.methods_mark;
      r.spec.campaign.methods.push_back(std::move(m));
    }
  }
  for (std::size_t i = 0; i < r.spec.campaign.methods.size(); ++i) {
    const scenario::MethodSpec& m = r.spec.campaign.methods[i];
    if (std::optional<Diagnostic> d = CheckMethod(hooks, m)) {
      // `FILE:L:C: error: campaign.methods[1]: unknown method ...` names the entry when the
      // problem is at the method's own mark (an option's problem is at the option).
      const bool at_method = d->mark.file == m.mark.file && d->mark.line == m.mark.line && d->mark.column == m.mark.column;
      if (d->key_path.empty() && at_method) d->key_path = "campaign.methods[" + std::to_string(i) + "]";
      Print(*d);
      ok = false;
    }
  }
  *spec = std::move(r.spec);  // resolved options are filled by ResolveCampaign, after the flags
  return ok;
}

// A validator whose complaint reads "'VALUE': expected WHAT" (CLI11 puts the flag in front).
CLI::Validator Expect(std::function<bool(const std::string&)> ok, const std::string& what, const std::string& name) {
  return CLI::Validator([ok, what](std::string& v) { return ok(v) ? std::string() : "'" + v + "': expected " + what; },
                        "", name);
}

// An integer in [lo, hi], digits only (no sign, no fraction).
CLI::Validator IntIn(long long lo, long long hi) {
  return Expect(
      [lo, hi](const std::string& v) {
        if (v.empty() || v.size() > 18 || !std::all_of(v.begin(), v.end(), [](char c) { return c >= '0' && c <= '9'; }))
          return false;
        const long long x = std::stoll(v);
        return x >= lo && x <= hi;
      },
      "an integer from " + std::to_string(lo) + " to " + std::to_string(hi), "int-range");
}

// One of the names.
CLI::Validator OneOf(const std::vector<std::string>& names) {
  std::string what;
  for (std::size_t i = 0; i < names.size(); ++i)
    what += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  return Expect([names](const std::string& v) { return std::find(names.begin(), names.end(), v) != names.end(); },
                what, "one-of");
}

// The campaign flags shared by `run` and `submit` (which keeps them as typed strings in its
// submit.json and has them parsed here, by the same options): typed, with CLI11 validators.
struct CampaignFlagValues {
  std::string scenario_file;
  std::vector<std::string> methods;
  std::vector<std::string> set_options;
  std::vector<std::string> planner_cmds;
  std::vector<std::string> plugins;
  std::vector<int> obstacles;
  int trials = 0;
  std::uint64_t seed = 0;
  CLI::Option *method_opt = nullptr, *obstacles_opt = nullptr, *trials_opt = nullptr, *seed_opt = nullptr;
};

void AddCampaignOptions(CLI::App* app, CampaignFlagValues* f, const std::vector<std::string>& method_names) {
  app->add_option("--scenario", f->scenario_file, "scenario/campaign YAML file")->required()->check(CLI::ExistingFile);
  f->method_opt = app->add_option("--method", f->methods,
                                  "methods to run, comma-separated (overrides the file); `spotsim methods` lists them: " +
                                      Join(method_names, ", "))
                      ->delimiter(',')
                      ->type_name("M[,M...]");
  app->add_option("--set-option", f->set_options,
                  "METHOD.OPTION=VALUE: set a method's option (repeatable; typed and checked like the file's "
                  "options; METHOD is a method or variant of the campaign)")
      ->type_name("M.OPT=VAL");
  app->add_option("--planner-cmd", f->planner_cmds,
                  "NAME=CMD: a process planner (docs/process-protocol.md) named NAME, CMD split at spaces, run in "
                  "the current folder, caps 1 m/s and 2 m/s^2 unless --set-option NAME.speed_mps=... (repeatable)")
      ->type_name("NAME=CMD");
  app->add_option("--plugin", f->plugins,
                  "PATH.so: load a planner plugin and add its methods (repeatable; README \"Add your own planner\")")
      ->type_name("PATH");
  f->obstacles_opt = app->add_option("--obstacles", f->obstacles, "obstacle counts, comma-separated (overrides the file)")
                         ->delimiter(',')
                         ->check(IntIn(0, 100000))
                         ->type_name("N[,N...]");
  f->trials_opt = app->add_option("--trials", f->trials, "trials per cell, 1 to 1000000 (overrides the file)")
                      ->check(IntIn(1, 1000000))
                      ->type_name("INT");
  f->seed_opt = app->add_option("--seed", f->seed, "campaign seed, unsigned 64-bit (overrides the file)")
                    ->check(Expect(
                        [](const std::string& s) {
                          const bool digits = !s.empty() && s.size() <= 20 &&
                                              std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
                          errno = 0;
                          if (digits) (void)std::strtoull(s.c_str(), nullptr, 10);
                          return digits && errno != ERANGE;
                        },
                        "an unsigned 64-bit integer", "uint64"))
                    ->type_name("UINT64");
}

// `--set-option METHOD.OPTION=VALUE`: the value typed as in a scenario file (true/false, a finite
// number, else a string) and checked by the registry; problems appended to *errors.
void ApplySetOption(const std::string& text, const CliHooks& hooks, scenario::ScenarioSpec* spec,
                    std::vector<Diagnostic>* errors) {
  const std::size_t dot = text.find('.'), eq = text.find('=');
  if (dot == std::string::npos || eq == std::string::npos || dot == 0 || eq < dot + 2) {
    errors->push_back(FlagDiagnostic("--set-option", "'" + text + "': expected METHOD.OPTION=VALUE"));
    return;
  }
  const std::string method = text.substr(0, dot), option = text.substr(dot + 1, eq - dot - 1), value = text.substr(eq + 1);
  scenario::MethodSpec* target = nullptr;
  std::vector<std::string> names;
  for (scenario::MethodSpec& m : spec->campaign.methods) {
    names.push_back(m.name);
    if (m.name == method) target = &m;
  }
  if (!target) {
    errors->push_back(FlagDiagnostic("--set-option", "'" + text + "': method '" + method +
                                                         "' is not in the campaign (its methods: " + Join(names, ", ") + ")"));
    return;
  }
  scenario::MethodSpec m = *target;
  m.options[option] = scenario::TypeOptionScalar(value, false);
  if (std::optional<Diagnostic> diag = CheckMethod(hooks, m)) {
    if (diag->mark.file.empty()) diag->key_path = "--set-option";
    errors->push_back(*diag);
    return;
  }
  *target = std::move(m);
}

// `--planner-cmd NAME=CMD`: a process-planner method (a variant of the process descriptor) added to
// the campaign's methods, so that --method and --set-option can name it; problems appended.
void AddPlannerCommand(const std::string& text, const CliHooks& hooks, scenario::ScenarioSpec* spec,
                       std::vector<Diagnostic>* errors) {
  const std::size_t eq = text.find('=');
  std::vector<std::string> argv;
  if (eq != std::string::npos) {
    std::istringstream words(text.substr(eq + 1));
    for (std::string w; words >> w;) argv.push_back(w);
  }
  if (eq == std::string::npos || eq == 0 || argv.empty()) {
    errors->push_back(FlagDiagnostic("--planner-cmd", "'" + text + "': expected NAME=COMMAND"));
    return;
  }
  scenario::MethodSpec m;
  m.name = text.substr(0, eq);
  m.command = argv;
  std::error_code ec;
  m.command_dir = std::filesystem::current_path(ec).string();
  if (ec) m.command_dir = ".";
  process::MakeProcessVariant(&m);
  for (const scenario::MethodSpec& other : spec->campaign.methods)
    if (other.name == m.name) {
      errors->push_back(FlagDiagnostic("--planner-cmd", "'" + m.name + "' is already a method of the campaign"));
      return;
    }
  if (std::optional<Diagnostic> d = CheckMethod(hooks, m)) {
    if (d->mark.file.empty()) d->key_path = "--planner-cmd";
    errors->push_back(*d);
    return;
  }
  spec->campaign.methods.push_back(std::move(m));
}

// Apply the parsed campaign flags over the file's campaign; shared by `run` and `submit`. File
// problems are printed, flag problems appended to *errors.
bool ResolveCampaign(const CampaignFlagValues& f, const CliHooks& hooks, scenario::ScenarioSpec* spec_out,
                     std::vector<Diagnostic>* errors) {
  scenario::ScenarioSpec& spec = *spec_out;
  // Plugins first: the file's methods may be theirs. A refused plugin stops here (exit 2).
  if (!LoadPlugins(hooks, f.plugins, "--plugin", errors)) return false;
  const bool file_ok = LoadAndCheck(f.scenario_file, hooks, &spec);
  for (const std::string& c : f.planner_cmds) AddPlannerCommand(c, hooks, &spec, errors);
  if (f.method_opt && f.method_opt->count() > 0) {
    std::vector<scenario::MethodSpec> chosen;
    for (std::size_t i = 0; i < f.methods.size(); ++i) {
      const std::string& name = f.methods[i];
      if (!name.empty() && std::find(f.methods.begin(), f.methods.begin() + static_cast<std::ptrdiff_t>(i), name) !=
                               f.methods.begin() + static_cast<std::ptrdiff_t>(i)) {
        errors->push_back(FlagDiagnostic("--method", "method '" + name + "' is listed twice"));
        continue;
      }
      scenario::MethodSpec m;
      m.name = name;
      for (const scenario::MethodSpec& fm : spec.campaign.methods) {
        if (fm.name == name) m = fm;  // keep the file's options for that method
      }
      if (name.empty()) {
        errors->push_back(FlagDiagnostic("--method", "empty method name"));
      } else if (std::optional<Diagnostic> d = CheckMethod(hooks, m)) {
        if (d->mark.file.empty()) d->key_path = "--method";
        errors->push_back(*d);
      }
      chosen.push_back(m);
    }
    spec.campaign.methods = chosen;
  }
  for (const std::string& s : f.set_options) ApplySetOption(s, hooks, &spec, errors);
  if (file_ok && errors->empty()) ResolveMethods(hooks, &spec);
  if (f.obstacles_opt && f.obstacles_opt->count() > 0) {
    std::vector<int> counts;
    for (int c : f.obstacles) {
      if (std::find(counts.begin(), counts.end(), c) != counts.end()) {
        errors->push_back(FlagDiagnostic("--obstacles", "count " + std::to_string(c) + " is given twice"));
      } else {
        counts.push_back(c);
      }
    }
    spec.obstacles.counts = counts;
  }
  if (f.trials_opt && f.trials_opt->count() > 0) spec.campaign.trials = f.trials;
  if (f.seed_opt && f.seed_opt->count() > 0) spec.campaign.seed = f.seed;
  return file_ok;
}

struct RunFlags {
  CampaignFlagValues campaign;
  std::string out, shard = "0/1", progress = "auto";
  int jobs = 1;
  double watchdog_s = -1.0;
  bool resume = false, trace = false, no_isolate = false, force_config = false;
  // `--trace [all|failures]`: the value as typed ("" when given alone = all).
  std::string trace_mode;
};

// `--shard I/N` as a CLI11 validator (campaign::ParseShard decides).
CLI::Validator ShardValidator() {
  return CLI::Validator(
      [](std::string& s) {
        campaign::Shard shard;
        std::string e;
        return campaign::ParseShard(s, &shard, &e) ? std::string() : e;
      },
      "", "shard");
}

int Run(const RunFlags& f, const CliHooks& hooks, const std::vector<std::string>& argv) {
  std::vector<Diagnostic> errors;
  campaign::RunOptions o;
  o.argv = argv;
  o.resume = f.resume;
  o.force_config = f.force_config;
  o.trace = f.trace;
  o.trace_failures_only = f.trace && f.trace_mode == "failures";
  o.isolate = !f.no_isolate;
  o.jobs = f.jobs;
  std::string e;
  campaign::ParseShard(f.shard, &o.shard, &e);  // checked by ShardValidator
  o.progress = f.progress == "always" ? campaign::ProgressMode::kAlways
               : f.progress == "never" ? campaign::ProgressMode::kNever
                                       : campaign::ProgressMode::kAuto;
  o.watchdog_s = f.watchdog_s;
  scenario::ScenarioSpec spec;
  const bool file_ok = ResolveCampaign(f.campaign, hooks, &spec, &errors);
  // Never a committed folder by default: results/ changes only when named with --out.
  o.out_dir = f.out.empty() ? "out/" + spec.name : f.out;
  Print(errors);
  if (!file_ok || !errors.empty()) return kExitBadInput;
  if (hooks.parse_only) return kExitOk;
  // One writer per folder, from before its state is read until the last byte is written.
  campaign::OutputLock lock;
  if (lock.Acquire(o.out_dir, &e) != campaign::OutputLock::Status::kHeld) {
    Print(FlagDiagnostic("--out", e));
    return kExitBadInput;
  }
  campaign::PreparedCampaign prepared;
  std::vector<std::string> prepare_errors;
  if (!campaign::PrepareCampaign(spec, o, &prepared, &prepare_errors)) {
    PrintLines(prepare_errors);
    lock.Release(true);  // refused: a folder made for the lock is removed again
    return kExitBadInput;
  }
  if (!hooks.run_trial) {
    std::cerr << "spotsim: internal error: this binary has no trial function (the closed loop is not built)\n";
    return kExitInternal;
  }
  if (prepared.torn_tail_bytes > 0) {
    Print(Diagnostic{SourceMark{o.out_dir + "/trials.csv", 0, 0}, "",
                     "dropping a torn last line (" + std::to_string(prepared.torn_tail_bytes) + " bytes)",
                     Severity::kNote});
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
  campaign::ParseTableFormat(format, &tf);  // checked by the option's IsMember
  std::vector<bench::TrialRecord> rows;
  Diagnostic d;
  long torn = 0;
  if (!campaign::ReadTrialsCsv(dir + "/trials.csv", &rows, &d, &torn)) {
    Print(d);
    return kExitBadInput;
  }
  if (torn > 0) Print(Diagnostic{SourceMark{dir + "/trials.csv", 0, 0}, "", "ends in a torn row (ignored)", Severity::kWarning});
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
      PrintLines(world_errors);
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

// One subcommand: its CLI11 node and what it does once parsed (its values live in the handler).
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> handle;
};

// `run`'s own options (the campaign flags are AddCampaignOptions'); returns the --trace option,
// whose count says whether --trace was given at all.
CLI::Option* AddRunOptions(CLI::App* run, RunFlags* rf) {
  run->add_option("--jobs", rf->jobs, "trials run in parallel, each in its own process, 1 to 4096")
      ->check(IntIn(1, 4096))
      ->type_name("INT")
      ->capture_default_str();
  run->add_option("--out", rf->out, "output folder (default out/<scenario name>)")->type_name("DIR");
  run->add_flag("--resume", rf->resume, "continue the campaign in --out, skipping the trials already there");
  run->add_flag("--force-config", rf->force_config,
                "with --resume: continue even if the scenario, seed or method options differ from DIR/meta.json");
  run->add_option("--shard", rf->shard, "run only the trials with index I mod N (0-based)")
      ->check(ShardValidator())
      ->type_name("I/N")
      ->capture_default_str();
  CLI::Option* trace_opt =
      run->add_option("--trace", rf->trace_mode,
                      "write DIR/traces/<method>-<obstacles>-<trial>.jsonl (alone: all; "
                      "failures: keep only the traces of trials that did not succeed)")
          ->expected(0, 1)
          ->check(Expect([](const std::string& v) { return v.empty() || v == "all" || v == "failures"; },
                         "all or failures", "trace-mode"))
          ->type_name("[all|failures]");
  run->add_option("--progress", rf->progress,
                  "progress on stderr: auto = only when stderr is a terminal (a redrawn line); always = also into "
                  "a file or pipe (a line every 5 %); never = none (nor the closing summary)")
      ->check(OneOf({"auto", "always", "never"}))
      ->type_name("auto|always|never")
      ->capture_default_str();
  run->add_option("--watchdog-s", rf->watchdog_s,
                  "per-trial wall-time limit [s] before the trial process is killed (default 60 + 20 x time_limit_s; 0: off)")
      ->check(Expect(
          [](const std::string& v) {
            char* end = nullptr;
            const double w = std::strtod(v.c_str(), &end);
            return !v.empty() && *end == '\0' && w >= 0 && std::isfinite(w);
          },
          "seconds >= 0", "seconds"))
      ->type_name("SECONDS");
  run->add_flag("--no-isolate", rf->no_isolate, "run trials in this process (debugging; a crash ends the campaign)");
  return trace_opt;
}

// `argv` must outlive the handler (SpotsimMain's copy of the command line).
Command AddRunCommand(CLI::App& app, const CliHooks& hooks, const std::vector<std::string>& argv) {
  auto rf = std::make_shared<RunFlags>();
  CLI::App* run = app.add_subcommand("run", "run a campaign (methods x obstacle counts x trials)");
  AddCampaignOptions(run, &rf->campaign, hooks.method_names);
  CLI::Option* trace_opt = AddRunOptions(run, rf.get());
  return {run, [rf, trace_opt, &hooks, &argv] {
            rf->trace = trace_opt->count() > 0;
            return Run(*rf, hooks, argv);
          }};
}

int Merge(const std::vector<std::string>& dirs, const std::string& out) {
  int rows = 0;
  std::string error;
  const int rc = campaign::MergeResults(dirs, out, &rows, &error);
  if (rc != 0) std::cerr << error << "\n";
  else std::cerr << "spotsim: merged " << rows << " rows into " << out << "/trials.csv\n";
  return rc;
}

Command AddMergeCommand(CLI::App& app) {
  struct Values {
    std::vector<std::string> dirs;
    std::string out;
  };
  auto v = std::make_shared<Values>();
  CLI::App* merge = app.add_subcommand("merge", "join the trials.csv of shard runs");
  merge->add_option("dirs", v->dirs, "result folders")->required()->check(CLI::ExistingDirectory);
  merge->add_option("--out", v->out, "output folder (must not hold a trials.csv)")->required()->type_name("DIR");
  return {merge, [v] { return Merge(v->dirs, v->out); }};
}

Command AddTableCommand(CLI::App& app, const CliHooks& hooks) {
  struct Values {
    std::string dir, format = "md";
  };
  auto v = std::make_shared<Values>();
  CLI::App* table = app.add_subcommand("table", "print Table I (success) and Table II (ablation)");
  table->add_option("dir", v->dir, "result folder (with trials.csv)")->required()->check(CLI::ExistingDirectory);
  table->add_option("--format", v->format, "md (with the paper's values), latex (booktabs) or csv (long format)")
      ->check(OneOf({"md", "latex", "csv"}))
      ->type_name("md|latex|csv")
      ->capture_default_str();
  return {table, [v, &hooks] { return Table(v->dir, v->format, hooks); }};
}

Command AddSchemaCommand(CLI::App& app) {
  auto format = std::make_shared<std::string>("md");
  CLI::App* schema = app.add_subcommand("schema", "print the scenario file's fields (results/SCHEMA.md \"Scenario files\")");
  schema->add_option("--format", *format, "md (the table in results/SCHEMA.md)")
      ->check(OneOf({"md"}))
      ->type_name("md")
      ->capture_default_str();
  return {schema, [format] {  // holds the bound --format (md is the only one)
            (void)format;
            std::cout << scenario::ScenarioSchemaMarkdown();
            return kExitOk;
          }};
}

Command AddMethodsCommand(CLI::App& app, const CliHooks& hooks) {
  auto format = std::make_shared<std::string>("text");
  auto plugins = std::make_shared<std::vector<std::string>>();
  CLI::App* methods = app.add_subcommand("methods", "list every method with its options (type, default, unit, meaning)");
  methods->add_option("--format", *format, "text, md (the README's list) or json (scripts/figures.py reads it)")
      ->check(OneOf({"text", "md", "json"}))
      ->type_name("text|md|json")
      ->capture_default_str();
  methods->add_option("--plugin", *plugins, "PATH.so: list a plugin's methods too (repeatable)")->type_name("PATH");
  return {methods, [format, plugins, &hooks] {
            std::vector<Diagnostic> errors;
            if (!LoadPlugins(hooks, *plugins, "--plugin", &errors)) {
              Print(errors);
              return kExitBadInput;
            }
            std::cout << MethodsListing(hooks.methods.empty() ? NamesOnly(hooks.method_names) : hooks.methods, *format);
            return kExitOk;
          }};
}

Command AddValidateCommand(CLI::App& app, const CliHooks& hooks) {
  auto files = std::make_shared<std::vector<std::string>>();
  CLI::App* validate = app.add_subcommand("validate", "check scenario files (exit 2 on any error)");
  validate->add_option("files", *files, "scenario files")->required();
  return {validate, [files, &hooks] { return Validate(*files, hooks); }};
}

// spotsim render (render_command.cpp): it runs inside the parse and leaves its exit code.
Command AddRender(CLI::App& app) {
  auto rc = std::make_shared<int>(kExitOk);
  CLI::App* render = AddRenderCommand(app, rc.get());
  return {render, [rc] { return *rc; }};
}

struct ReportFlags {
  std::string dir, out;
  int max_clips = -1;
};

int Report(const ReportFlags& f, const CliHooks& hooks) {
#ifdef SPOT_HAVE_REPORT
  report::ReportRequest rq;
  rq.method_caps = hooks.method_caps;
  if (!hooks.default_methods.empty()) rq.compare_reference = hooks.default_methods.front();
  rq.dir = f.dir;
  rq.max_clips = f.max_clips;
  rq.figures_script = std::string(SPOT_SOURCE_DIR) + "/scripts/figures.py";
  if (f.max_clips < -1) {
    Print(FlagDiagnostic("--max-clips", "must be >= 0"));
    return kExitBadInput;
  }
  // The rows pass the shared reader's checks first (unique keys, finite numbers, LF line ends),
  // as in every other reader.
  {
    std::vector<bench::TrialRecord> rows;
    Diagnostic d;
    if (!campaign::ReadTrialsCsv(f.dir + "/trials.csv", &rows, &d)) {
      Print(d);
      return kExitBadInput;
    }
  }
  // The report folder is replaced whole (campaign::FolderReplacement), under its lock.
  const std::string out = f.out.empty() ? f.dir + "/report" : f.out;
  std::ifstream result_files[] = {std::ifstream(out + "/trials.csv"), std::ifstream(out + "/meta.json")};
  if (result_files[0] || result_files[1]) {
    Print(FlagDiagnostic("--out", out + " holds a campaign (trials.csv or meta.json); the report replaces its folder "
                                        "whole, so give it a folder of its own"));
    return kExitBadInput;
  }
  campaign::OutputLock lock;
  std::string e;
  if (lock.Acquire(out, &e) != campaign::OutputLock::Status::kHeld) {
    Print(FlagDiagnostic("--out", e));
    return kExitBadInput;
  }
  campaign::FolderReplacement replacement;
  if (!replacement.Begin(out, &e)) {
    std::cerr << "spotsim: internal error: " << e << "\n";
    return kExitInternal;
  }
  rq.out_dir = replacement.temp_dir();
  const std::string replacement_name = rq.out_dir;
  std::ostringstream log;
  const int rc = report::WriteReport(rq, log, std::cerr);
  if (rc != kExitOk) return rc;  // the old report stays
  if (!replacement.Commit(&e)) {
    std::cerr << "spotsim: internal error: " << e << "\n";
    return kExitInternal;
  }
  std::string text = log.str();  // name the folder, not its temporary
  for (std::size_t at; (at = text.find(replacement_name)) != std::string::npos;)
    text.replace(at, replacement_name.size(), out);
  std::cerr << text;
  return kExitOk;
#else
  (void)f;
  (void)hooks;
  std::cerr << "spotsim: internal error: this spotsim was built without the report (needs the renderer)\n";
  return kExitInternal;
#endif
}

// spotsim report (bench/report).
Command AddReportCommand(CLI::App& app, const CliHooks& hooks) {
  auto f = std::make_shared<ReportFlags>();
  CLI::App* report = app.add_subcommand("report", "write a static HTML page of a campaign (tables, figures, failure gallery)");
  report->add_option("dir", f->dir, "result folder (with trials.csv)")->required()->check(CLI::ExistingDirectory);
  report->add_option("--out", f->out, "output folder (default DIR/report)");
  report->add_option("--max-clips", f->max_clips,
                     "render clips for at most N failed trials (first failure of each method and obstacle count "
                     "first); the rest get the command that makes them (default: all)")
      ->check(CLI::NonNegativeNumber);
  return {report, [f, &hooks] { return Report(*f, hooks); }};
}

// spotsim submit / status (bench/cluster), resolving the campaign flags exactly as `run` does:
// the typed strings submit.json keeps go through the same options as `run`'s.
bool ResolveClusterCampaign(const CliHooks& hooks, const cluster::CampaignFlags& c, scenario::ScenarioSpec* spec) {
  CLI::App flags{"campaign flags", "spotsim submit"};
  CampaignFlagValues f;
  AddCampaignOptions(&flags, &f, hooks.method_names);
  std::vector<std::string> args;
  auto add = [&args](const char* name, const std::string& v) {
    if (!v.empty()) args.insert(args.end(), {std::string(name) + "=" + v});
  };
  add("--scenario", c.scenario_file);
  add("--method", c.methods);
  add("--obstacles", c.obstacles);
  add("--trials", c.trials);
  add("--seed", c.seed);
  for (std::size_t b = 0; b < c.plugins.size();) {
    const std::size_t e = std::min(c.plugins.find(',', b), c.plugins.size());
    add("--plugin", c.plugins.substr(b, e - b));
    b = e + 1;
  }
  std::reverse(args.begin(), args.end());  // CLI11 parses a vector from its back
  try {
    flags.parse(args);
  } catch (const CLI::ParseError& e) {
    Print(FlagDiagnostic("", e.what()));
    return false;
  }
  std::vector<Diagnostic> errors;
  const bool ok = ResolveCampaign(f, hooks, spec, &errors);
  Print(errors);
  return ok && errors.empty();
}

// Both run inside the parse and leave their exit code.
std::vector<Command> AddClusterCommands(CLI::App& app, const CliHooks& hooks, const std::vector<std::string>& argv) {
  auto resolve = [&hooks](const cluster::CampaignFlags& c, scenario::ScenarioSpec* spec) {
    return ResolveClusterCampaign(hooks, c, spec);
  };
  auto rc = std::make_shared<int>(kExitOk);
  CLI::App* submit = cluster::AddSubmitCommand(app, resolve, argv, rc.get());
  CLI::App* status = cluster::AddStatusCommand(app, resolve, rc.get());
  return {{submit, [rc] { return *rc; }}, {status, [rc] { return *rc; }}};
}

// spotsim compare (bench/compare): it runs inside the parse and leaves its exit code.
Command AddCompare(CLI::App& app, const CliHooks& hooks) {
  auto rc = std::make_shared<int>(kExitOk);
  CLI::App* compare = compare::AddCompareCommand(app, rc.get(), hooks.default_methods);
  return {compare, [rc] { return *rc; }};
}

// spotsim export (bench/results_db), with every method's declared options for resolved_options.
Command AddExport(CLI::App& app, const CliHooks& hooks) {
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> defaults;
  for (const MethodInfo& m : hooks.methods)
    for (const MethodOptionInfo& o : m.options) defaults[m.name].push_back({o.name, o.default_value});
  auto rc = std::make_shared<int>(kExitOk);
  CLI::App* exp = results_db::AddExportCommand(app, std::move(defaults), rc.get());
  return {exp, [rc] { return *rc; }};
}

// The message for a failed parse; a mistyped subcommand gets "did you mean".
std::string ParseErrorMessage(CLI::App& app, const CLI::ParseError& e, int argc, char** argv) {
  std::string msg = e.what();
  if (argc >= 2 && argv[1][0] != '-') {
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) names.push_back(sub->get_name());
    if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
      msg = "unknown command '" + std::string(argv[1]) + "'";
      const std::string s = scenario::SuggestClosest(argv[1], names);
      if (!s.empty()) msg += "; did you mean '" + s + "'?";
      msg += " (commands: " + Join(names, ", ") + ")";
    }
  }
  return msg;
}

std::string VersionText() {
  return std::string("spotsim ") + campaign::BuildGitRevision() +
         (campaign::BuildGitDirty() ? " (dirty: built with uncommitted changes)" : "") + "\ncompiler " +
         campaign::CompilerVersion();
}

}  // namespace

int SpotsimMain(int argc, char** argv, const CliHooks& hooks) {
  // A file-size limit (ulimit -f) must be an error, not a silent death: with SIGXFSZ ignored a
  // write beyond it fails with EFBIG, which every writer checks (exit 1 with a message). Trial
  // processes inherit it.
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"spotsim: batch benchmark of UAV planners among moving obstacles (SPOT, ICRA 2026)", "spotsim"};
  app.require_subcommand(1);
  app.set_version_flag("--version", VersionText());
  const std::vector<std::string> all_args(argv, argv + argc);

  // In the order `spotsim --help` lists them.
  const Command run = AddRunCommand(app, hooks, all_args);
  std::vector<Command> commands = {run,
                                   AddMergeCommand(app),
                                   AddTableCommand(app, hooks),
                                   AddSchemaCommand(app),
                                   AddMethodsCommand(app, hooks),
                                   AddValidateCommand(app, hooks),
                                   AddRender(app),
                                   AddReportCommand(app, hooks),
                                   AddCompare(app, hooks),
                                   AddExport(app, hooks)};
  for (Command& c : AddClusterCommands(app, hooks, all_args)) commands.push_back(std::move(c));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    Print(FlagDiagnostic("", ParseErrorMessage(app, e, argc, argv)));
    return kExitBadInput;
  }
  if (hooks.parse_only && !run.app->parsed()) return kExitOk;
  try {
    for (const Command& c : commands)
      if (c.app->parsed()) return c.handle();
  } catch (const std::exception& ex) {
    std::cerr << "spotsim: internal error: " << ex.what() << "\n";
    return kExitInternal;
  }
  return kExitBadInput;
}

}  // namespace spot::cli
