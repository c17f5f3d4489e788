// `spotsim render` through CLI11 exactly as spotsim parses it: frames written for good flags,
// exit code 2 with a "spotsim: error:" message for bad ones.
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "spot/cli/render_command.hpp"

namespace {

namespace fs = std::filesystem;

const char* kTrace =
    R"({"type":"header","arena":{"lo":[0,-8,0],"hi":[16,8,5]},"start":[0,0,1.5],"goal":[16,0,1.5],"cylinders":[{"center_xy":[8,0],"radius_m":0.5,"height_m":5,"velocity_xy":[0.2,0.1]}]}
{"type":"state","t":0,"p":[0,0,1.5],"v":[0,0,0],"q":[1,0,0,0]}
{"type":"state","t":2,"p":[2,0,1.5],"v":[1,0,0],"q":[1,0,0,0]}
)";

// Parse argv with a fresh App holding only the render command; returns its exit code, or the
// CLI11 parse error's code (nonzero) when parsing itself failed.
int RunCli(std::vector<std::string> args) {
  CLI::App app{"test", "spotsim"};
  app.require_subcommand(1);
  int rc = -1;
  CLI::App* render = spot::cli::AddRenderCommand(app, &rc);
  std::vector<char*> argv;
  std::string prog = "spotsim";
  argv.push_back(prog.data());
  for (std::string& a : args) argv.push_back(a.data());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError& e) {
    return e.get_exit_code() == 0 ? 0 : 100 + e.get_exit_code();
  }
  EXPECT_TRUE(render->parsed());
  return rc;
}

TEST(RenderCommand, WritesTheRequestedFramesAndViews) {
  const std::string dir = ::testing::TempDir() + "/spot_render_cmd";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string trace = dir + "/t.jsonl";
  std::ofstream(trace) << kTrace;
  EXPECT_EQ(RunCli({"render", "--trace", trace, "--every", "1", "--view", "both", "--width", "80",
                    "--height", "60", "--out", dir + "/frames"}),
            0);
  for (const char* name : {"frame_top_00000.000.png", "frame_top_00001.000.png", "frame_top_00002.000.png",
                           "frame_chase_00002.000.png"})
    EXPECT_TRUE(fs::exists(dir + "/frames/" + name)) << name;
  EXPECT_EQ(RunCli({"render", "--trace", trace, "--at", "1.5", "--out", dir + "/one"}), 0);
  EXPECT_TRUE(fs::exists(dir + "/one/frame_top_00001.500.png"));
}

TEST(RenderCommand, BadFlagsExitTwo) {
  const std::string dir = ::testing::TempDir() + "/spot_render_cmd_bad";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string trace = dir + "/t.jsonl";
  std::ofstream(trace) << kTrace;
  // Typed options with validators: rejected by CLI11 itself (> 100 here; spotsim maps it to exit 2).
  EXPECT_GT(RunCli({"render", "--trace", trace, "--view", "side", "--at", "1", "--out", dir + "/o"}), 100);
  EXPECT_GT(RunCli({"render", "--trace", trace, "--at", "1", "--every", "1", "--out", dir + "/o"}), 100);
  EXPECT_EQ(RunCli({"render", "--trace", dir + "/missing.jsonl", "--at", "1", "--out", dir + "/o"}), 2);
  EXPECT_GT(RunCli({"render", "--trace", trace, "--width", "-3", "--at", "1", "--out", dir + "/o"}), 100);
  EXPECT_GT(RunCli({"render", "--trace", trace, "--supersample", "7", "--at", "1", "--out", dir + "/o"}), 100);
  EXPECT_GT(RunCli({"render", "--trace", trace, "--every", "0", "--out", dir + "/o"}), 100);
  // Neither --at nor --every (nor --clip): refused, instead of silently drawing one frame.
  EXPECT_EQ(RunCli({"render", "--trace", trace, "--out", dir + "/o"}), 2);
  EXPECT_FALSE(fs::exists(dir + "/o"));
  // Neither --out nor --clip: refused by the command (exit 2, nothing written).
  EXPECT_EQ(RunCli({"render", "--trace", trace}), 2);
  EXPECT_EQ(RunCli({"render", "--trace", trace, "--last", "2", "--out", dir + "/o"}), 2);  // --last needs --clip
  EXPECT_FALSE(fs::exists(dir + "/o"));
  // A non-numeric --at is a CLI11 parse error (spotsim maps it to exit 2).
  EXPECT_GT(RunCli({"render", "--trace", trace, "--at", "soon", "--out", dir + "/o"}), 100);
}

}  // namespace
