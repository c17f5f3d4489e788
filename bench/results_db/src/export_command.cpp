#include "spot/results_db/export_command.hpp"

#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>

#include "spot/results_db/export.hpp"

namespace spot::results_db {

CLI::App* AddExportCommand(CLI::App& app, std::map<std::string, std::vector<std::pair<std::string, std::string>>> method_defaults,
                           int* exit_code) {
  auto rq = std::make_shared<ExportRequest>();
  rq->method_defaults = std::move(method_defaults);
  CLI::App* cmd = app.add_subcommand("export", "add result folders to a SQLite database (campaigns, methods, cells, trials)");
  cmd->add_option("dirs", rq->dirs, "result folders (trials.csv and meta.json)")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--sqlite", rq->sqlite_path, "database file (created when missing; written atomically)")
      ->required()
      ->type_name("FILE");
  cmd->callback([rq, exit_code] {
    ExportSummary s;
    std::string error;
    *exit_code = ExportSqlite(*rq, &s, &error);
    if (*exit_code != 0) {
      std::cerr << "spotsim: export: error: " << error << "\n";
      return;
    }
    std::cerr << "spotsim: export: " << s.campaigns_added << " campaign(s) and " << s.trials_added << " trial(s) added to "
              << rq->sqlite_path << " (" << s.campaigns_known << " campaign(s) and " << s.trials_known
              << " trial(s) already there)\n";
  });
  return cmd;
}

}  // namespace spot::results_db
