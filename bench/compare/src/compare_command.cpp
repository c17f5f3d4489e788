#include "spot/compare/compare_command.hpp"

#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>
#include <utility>

#include "spot/compare/compare.hpp"
#include "spot/compare/equivalence.hpp"

namespace spot::compare {

CLI::App* AddCompareCommand(CLI::App& app, int* exit_code, std::vector<std::string> preferred_references) {
  struct Values {
    CompareRequest rq;
    std::string format = "md";
    bool equivalence = false;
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
  cmd->add_flag("--equivalence", v->equivalence,
               "also judge whether B keeps A's verdict (McNemar, length and time at 5 % after Holm, B inside "
               "A's Wilson interval); md and json");
  cmd->callback([v, exit_code] {
    if (v->equivalence && v->format == "csv") {
      std::cerr << "spotsim: compare: error: --equivalence is written in md and json, not csv\n";
      *exit_code = 2;
      return;
    }
    CompareFormat format = CompareFormat::kMarkdown;
    ParseCompareFormat(v->format, &format);
    CompareResult result;
    std::string error;
    *exit_code = Compare(v->rq, &result, &error);
    if (*exit_code != 0) {
      std::cerr << "spotsim: compare: error: " << error << "\n";
      return;
    }
    const Equivalence e = v->equivalence ? JudgeEquivalence(result) : Equivalence{};
    std::cout << RenderCompare(result, format, v->equivalence ? &e : nullptr);
  });
  return cmd;
}

}  // namespace spot::compare
