#include "spot/compare/compare_command.hpp"

#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>
#include <utility>

#include "spot/compare/compare.hpp"

namespace spot::compare {

CLI::App* AddCompareCommand(CLI::App& app, int* exit_code, std::vector<std::string> preferred_references) {
  struct Values {
    CompareRequest rq;
    std::string format = "md";
  };
  auto v = std::make_shared<Values>();
  v->rq.preferred_references = std::move(preferred_references);
  CLI::App* cmd = app.add_subcommand(
      "compare", "paired comparison of methods on the same worlds (exact McNemar, signed-rank, Holm)");
  cmd->add_option("dirs", v->rq.dirs, "result folder(s): one (its methods) or several (the same worlds)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--methods", v->rq.methods, "methods (labels) to compare, comma-separated (default: all)")
      ->delimiter(',')
      ->type_name("A,B,...");
  cmd->add_option("--reference", v->rq.reference,
                  "the method every other is compared with (default: the first of --methods, else the first paper method present)")
      ->type_name("LABEL");
  cmd->add_option("--as", v->rq.as, "label a campaign's method: CAMPAIGN:method=label,... (CAMPAIGN: folder name)")
      ->type_name("C:m=l,...");
  cmd->add_option("--format", v->format, "md, csv or json")
      ->check(CLI::IsMember({"md", "csv", "json"}))
      ->type_name("md|csv|json")
      ->capture_default_str();
  cmd->callback([v, exit_code] {
    CompareFormat format = CompareFormat::kMarkdown;
    ParseCompareFormat(v->format, &format);
    CompareResult result;
    std::string error;
    *exit_code = Compare(v->rq, &result, &error);
    if (*exit_code != 0) {
      std::cerr << "spotsim: compare: error: " << error << "\n";
      return;
    }
    std::cout << RenderCompare(result, format);
  });
  return cmd;
}

}  // namespace spot::compare
