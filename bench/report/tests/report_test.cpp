// End-to-end properties of issue 15, with the real spotsim on real campaigns (the `straight`
// method collides within seconds on the paper's world):
// - `run --trace failures` keeps exactly the traces of the trials that did not succeed, and
//   meta.json counts them; `--trace` alone keeps all;
// - `render --clip`: requested frame count and size, first and last frames differ, the collision
//   mark at the projected contact point on the frame at the collision instant, byte-identical
//   across two renders;
// - `report`: opened in headless Chromium (DOM dump), every Table I cell and every gallery entry
//   is in the DOM, every image it references exists and decodes, a screenshot is not blank;
// - bad input exits 2 and writes nothing.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "spot/campaign/csv.hpp"
#include "spot/campaign/runner.hpp"
#include "spot/campaign/stats.hpp"
#include "spot/render/gif.hpp"
#include "spot/render/image.hpp"
#include "spot/report/report.hpp"
#include "spot/trace/trace_scene.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kSpotsim = SPOTSIM;
const std::string kSource = SPOT_SOURCE_DIR;

struct Result {
  int exit_code = -1;
  std::string out, err;
};

std::string Slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Tmp(const std::string& name) {
  const std::string d = ::testing::TempDir() + "/report_test_" + std::to_string(::getpid()) + "_" + name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

Result RunTool(const std::string& binary, const std::vector<std::string>& args) {
  static int counter = 0;
  const std::string log = ::testing::TempDir() + "/report_test_log_" + std::to_string(::getpid()) + "_" +
                          std::to_string(counter++);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int o = ::open((log + ".out").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open((log + ".err").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(o, 1);
    ::dup2(e, 2);
    ::setenv("LP_NUM_THREADS", "1", 1);
    std::vector<char*> argv{const_cast<char*>(binary.c_str())};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(binary.c_str(), argv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  Result r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = Slurp(log + ".out");
  r.err = Slurp(log + ".err");
  return r;
}

std::set<std::string> FilesIn(const std::string& dir) {
  std::set<std::string> s;
  if (!fs::is_directory(dir)) return s;
  for (const auto& e : fs::recursive_directory_iterator(dir)) s.insert(fs::relative(e.path(), dir).string());
  return s;
}

std::vector<spot::bench::TrialRecord> Rows(const std::string& dir) {
  std::vector<spot::bench::TrialRecord> rows;
  std::string e;
  EXPECT_TRUE(spot::campaign::ReadTrialsCsv(dir + "/trials.csv", &rows, &e)) << e;
  return rows;
}

// The names of the traces the failed trials of dir should have.
std::set<std::string> FailedTraceNames(const std::string& dir) {
  std::set<std::string> s;
  for (const auto& r : Rows(dir))
    if (r.outcome != spot::bench::Outcome::kSuccess)
      s.insert(r.method + "-" + std::to_string(r.obstacles) + "-" + std::to_string(r.trial) + ".jsonl");
  return s;
}

// A small paper campaign with failures (straight collides) and successes, traced on failures;
// made once for the whole suite.
class Campaign : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(Tmp("paper") + "/c");
    const Result r = RunTool(kSpotsim, {"run", "--scenario", kSource + "/scenarios/paper.yaml", "--method", "straight",
                                    "--obstacles", "0,30", "--trials", "3", "--jobs", "2", "--trace", "failures",
                                    "--progress", "never", "--out", *dir_});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string* dir_;
};
std::string* Campaign::dir_ = nullptr;

TEST_F(Campaign, TraceFailuresKeepsExactlyTheFailedTrialsTraces) {
  const std::set<std::string> want = FailedTraceNames(*dir_);
  ASSERT_FALSE(want.empty()) << "the campaign should have failures";
  ASSERT_LT(want.size(), Rows(*dir_).size()) << "and successes";
  EXPECT_EQ(FilesIn(*dir_ + "/traces"), want);
  const nlohmann::json meta = nlohmann::json::parse(Slurp(*dir_ + "/meta.json"));
  EXPECT_EQ(meta["traces"]["mode"], "failures");
  EXPECT_EQ(meta["traces"]["files"].get<std::size_t>(), want.size());
  long long bytes = 0;
  for (const std::string& n : want) bytes += static_cast<long long>(fs::file_size(*dir_ + "/traces/" + n));
  EXPECT_EQ(meta["traces"]["bytes"].get<long long>(), bytes);
}

TEST(TraceFailures, SmokeCampaignKeepsExactlyTheFailedTrialsAndTraceAloneKeepsAll) {
  const std::string d = Tmp("smoke");
  const std::string sc = kSource + "/scenarios/smoke.yaml";
  Result r = RunTool(kSpotsim, {"run", "--scenario", sc, "--trace", "failures", "--jobs", "2", "--progress", "never",
                            "--out", d + "/f"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(FilesIn(d + "/f/traces"), FailedTraceNames(d + "/f"));
  r = RunTool(kSpotsim, {"run", "--scenario", sc, "--obstacles", "5", "--trace", "--progress", "never", "--out", d + "/a"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::set<std::string> all;
  for (const auto& row : Rows(d + "/a")) all.insert("straight-5-" + std::to_string(row.trial) + ".jsonl");
  EXPECT_EQ(FilesIn(d + "/a/traces"), all);
  // A bad mode is bad input: exit 2, nothing written.
  r = RunTool(kSpotsim, {"run", "--scenario", sc, "--trace", "some", "--out", d + "/bad"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("all or failures"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d + "/bad"));
}

// The first failed trial that collided, with its trace.
bool FirstCollision(const std::string& dir, spot::bench::TrialRecord* out) {
  for (const auto& r : Rows(dir))
    if (r.outcome == spot::bench::Outcome::kCollision) {
      *out = r;
      return true;
    }
  return false;
}

TEST_F(Campaign, ClipHasTheRequestedFramesAndMarksTheCollisionAtTheContactPoint) {
  spot::bench::TrialRecord col;
  ASSERT_TRUE(FirstCollision(*dir_, &col));
  const std::string trace = spot::campaign::TracePath(*dir_, col.method, col.obstacles, col.trial);
  const std::string d = Tmp("clip");
  spot::trace::Trace tr;
  spot::trace::TraceError te;
  ASSERT_TRUE(spot::trace::ReadTrace(trace, &tr, &te)) << te.to_string();
  const double t_end = tr.t_end_s();
  const spot::render::ClipTimeline tl = spot::trace::BuildTimeline(tr);
  ASSERT_TRUE(tl.collision_t_s && tl.contact_p_world);
  const double t_c = *tl.collision_t_s;
  ASSERT_GT(t_c, 2.0);
  // 2 s at 10 fps ending at the collision instant: 21 frames, the last at t_c.
  char from[32], to[32];
  std::snprintf(from, sizeof from, "%.6f", t_c - 2.0);
  std::snprintf(to, sizeof to, "%.6f", t_c);
  for (const char* view : {"top", "chase"}) {
    const std::string gif = d + "/" + view + ".gif";
    const Result r = RunTool(kSpotsim, {"render", "--trace", trace, "--clip", gif, "--from", from, "--to", to, "--fps",
                                    "10", "--view", view, "--size", "240x180"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::vector<spot::render::Image> frames;
    std::string e;
    ASSERT_TRUE(spot::render::ReadGif(gif, &frames, &e)) << e;
    ASSERT_EQ(frames.size(), 21u);
    for (const auto& f : frames) {
      EXPECT_EQ(f.width, 240);
      EXPECT_EQ(f.height, 180);
    }
    EXPECT_NE(frames.front().rgba, frames.back().rgba);
    // The oracle: the contact point projected by the camera of the scene at t_c.
    spot::render::RenderOptions o;
    o.width_px = 240, o.height_px = 180;
    spot::render::View v;
    ASSERT_TRUE(spot::render::ParseView(view, &v));
    const spot::render::Scene scene = spot::trace::BuildScene(tr, spot::trace::FrameAt(tr, t_c));
    spot::Vec2 px;
    ASSERT_TRUE(spot::render::MakeCamera(scene, v, o).project(*tl.contact_p_world, &px));
    const int x = static_cast<int>(px.x()), y = static_cast<int>(px.y());
    ASSERT_TRUE(x >= 0 && y >= 0 && x < 240 && y < 180) << view << " " << x << "," << y;
    auto red = [](const spot::render::Image& im, int xx, int yy) {
      const std::uint8_t* p = im.at(xx, yy);
      return p[0] == 255 && p[1] == 0 && p[2] == 0;
    };
    EXPECT_TRUE(red(frames.back(), x, y)) << view << ": no collision mark at the contact point " << x << "," << y;
    EXPECT_FALSE(red(frames.front(), x, y)) << view << ": the mark is there 2 s before the collision";
    if (std::string(view) == "top") {
      // The contact point is on the vehicle's disc: within its radius (plus the obstacle
      // surface's gap at the instant, < 0.3 m) of the vehicle in the picture.
      spot::Vec2 pv;
      ASSERT_TRUE(spot::render::MakeCamera(scene, v, o).project(scene.vehicle->p, &pv));
      spot::Vec2 p1, p0;
      MakeCamera(scene, v, o).project(spot::Vec3(1, 0, 0), &p1);
      MakeCamera(scene, v, o).project(spot::Vec3(0, 0, 0), &p0);
      const double px_per_m = (p1 - p0).norm();
      EXPECT_LE((px - pv).norm(), (scene.vehicle->radius_m + 0.3) * px_per_m);
    }
  }
  // Byte-identical across two renders.
  const Result a = RunTool(kSpotsim, {"render", "--trace", trace, "--clip", d + "/a.gif", "--last", "1", "--fps", "5"});
  const Result b = RunTool(kSpotsim, {"render", "--trace", trace, "--clip", d + "/b.gif", "--last", "1", "--fps", "5"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_EQ(Slurp(d + "/a.gif"), Slurp(d + "/b.gif"));
  std::vector<spot::render::Image> fr;
  std::string e;
  ASSERT_TRUE(spot::render::ReadGif(d + "/a.gif", &fr, &e)) << e;
  EXPECT_EQ(fr.size(), 6u);
  EXPECT_EQ(fr[0].width, 480);
  EXPECT_EQ(fr[0].height, 360);
  (void)t_end;
}

TEST_F(Campaign, BadInputExitsTwoAndWritesNothing) {
  spot::bench::TrialRecord col;
  ASSERT_TRUE(FirstCollision(*dir_, &col));
  const std::string trace = spot::campaign::TracePath(*dir_, col.method, col.obstacles, col.trial);
  const std::string d = Tmp("bad");
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::vector<Case> cases = {
      {{"render", "--trace", d + "/missing.jsonl", "--clip", d + "/o/x.gif"}, "missing.jsonl"},
      {{"render", "--trace", trace, "--clip", d + "/o/x.gif", "--from", "3", "--to", "1"}, "--from 3 is after --to 1"},
      {{"render", "--trace", trace, "--clip", d + "/o/x.gif", "--from", "9999"}, "after the trace's end"},
      {{"render", "--trace", trace, "--clip", d + "/o/x.gif", "--last", "2", "--from", "1"}, "--last excludes"},
      {{"render", "--trace", trace, "--clip", d + "/o/x.gif", "--view", "both"}, "one view"},
      {{"render", "--trace", trace, "--clip", d + "/o/x.gif", "--size", "12by3"}, "--size"},
      {{"report", d}, "trials.csv"},
      {{"report", d, "--out", d + "/o"}, "trials.csv"},
  };
  for (const Case& c : cases) {
    const Result r = RunTool(kSpotsim, c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args[0] << " " << c.says << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d + "/o")) << c.says;
    EXPECT_FALSE(fs::exists(d + "/report")) << c.says;
  }
}

// Every src= and href= of a page.
std::vector<std::string> Links(const std::string& html, const char* attr) {
  std::vector<std::string> v;
  const std::regex re(std::string(attr) + "=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), re); it != std::sregex_iterator(); ++it)
    v.push_back((*it)[1]);
  return v;
}

std::string Chromium() {
  for (const char* p : {"/usr/bin/chromium-headless-shell", "/usr/bin/chromium"})
    if (::access(p, X_OK) == 0) return p;
  return "";
}

std::vector<std::string> ChromiumArgs(const std::string& profile) {
  return {"--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
          "--disable-background-networking", "--disable-component-update", "--disable-sync",
          "--user-data-dir=" + profile};
}


// A screenshot of the page in headless Chromium is not blank: many distinct colours, not one background.
void ExpectScreenshotNotBlank(const std::string& chromium, const std::string& page, const std::string& shot,
                              const std::string& profile) {
  std::vector<std::string> args = ChromiumArgs(Tmp(profile));
  args.push_back("--screenshot=" + shot);
  args.push_back("--window-size=1200,1600");
  args.push_back("file://" + fs::absolute(page).string());
  const Result s = RunTool(chromium, args);
  ASSERT_EQ(s.exit_code, 0) << s.err;
  spot::render::Image im;
  std::string e;
  ASSERT_TRUE(spot::render::ReadPng(shot, &im, &e)) << e;
  std::set<std::uint32_t> colours;
  int non_white = 0;
  for (int y = 0; y < im.height; y += 2)
    for (int x = 0; x < im.width; x += 2) {
      const std::uint8_t* p = im.at(x, y);
      colours.insert((p[0] << 16) | (p[1] << 8) | p[2]);
      non_white += (p[0] < 240 || p[1] < 240 || p[2] < 240);
    }
  EXPECT_GT(colours.size(), 50u);
  EXPECT_GT(non_white, im.width * im.height / 4 / 50);
}

TEST_F(Campaign, ReportOpensInHeadlessChromiumWithEveryCellEntryAndImage) {
  const std::string chromium = Chromium();
  ASSERT_FALSE(chromium.empty()) << "chromium-headless-shell is not installed (scripts/setup installs it)";
  const std::string out = Tmp("report") + "/r";
  // One clip: the first failure; the others are listed with the command that makes theirs.
  const Result r = RunTool(kSpotsim, {"report", *dir_, "--out", out, "--max-clips", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string page = out + "/index.html";
  ASSERT_TRUE(fs::exists(page));

  std::vector<std::string> args = ChromiumArgs(Tmp("profile1"));
  args.push_back("--dump-dom");
  args.push_back("file://" + fs::absolute(page).string());
  const Result dom = RunTool(chromium, args);
  ASSERT_EQ(dom.exit_code, 0) << dom.err;
  const std::string& html = dom.out;
  ASSERT_NE(html.find("Table I"), std::string::npos) << html.substr(0, 500);

  // Every Table I cell, with the Wilson interval of the stats code.
  const auto rows = Rows(*dir_);
  std::map<int, std::pair<int, int>> cells;  // obstacles -> (success, n)
  for (const auto& row : rows) {
    auto& c = cells[row.obstacles];
    c.second += 1;
    c.first += row.outcome == spot::bench::Outcome::kSuccess;
  }
  for (const auto& [obstacles, c] : cells) {
    const spot::campaign::Interval w = spot::campaign::WilsonInterval(c.first, c.second);
    char want[160];
    std::snprintf(want, sizeof want, "data-obstacles=\"%d\">%.1f [%.1f, %.1f] n=%d", obstacles, 100.0 * c.first / c.second,
                  100.0 * w.lo, 100.0 * w.hi, c.second);
    EXPECT_NE(html.find(want), std::string::npos) << want;
  }
  // Every failed trial is in the gallery: with a trace link and clips, or the command for them.
  int clips = 0;
  for (const auto& row : rows) {
    if (row.outcome == spot::bench::Outcome::kSuccess) continue;
    const std::string stem = row.method + "-" + std::to_string(row.obstacles) + "-" + std::to_string(row.trial);
    const std::size_t at = html.find("id=\"fail-" + stem + "\"");
    ASSERT_NE(at, std::string::npos) << stem;
    std::size_t end = html.find("class=\"fail\"", at);
    if (end == std::string::npos) end = html.find("</body>", at);
    const std::string entry = html.substr(at, end - at);
    EXPECT_NE(entry.find(stem + ".jsonl"), std::string::npos) << entry;
    EXPECT_NE(entry.find(std::to_string(row.seed)), std::string::npos) << "its trials.csv row";
    if (entry.find(stem + "-top.gif\"") != std::string::npos) {
      ++clips;
      EXPECT_NE(entry.find(stem + "-chase.gif\""), std::string::npos);
    } else {
      EXPECT_NE(entry.find("render --trace"), std::string::npos) << entry;
    }
  }
  EXPECT_EQ(clips, 1);
  // Every image exists and decodes; every link points at a file.
  int images = 0;
  for (const std::string& src : Links(html, "src")) {
    const std::string p = out + "/" + src;
    ASSERT_TRUE(fs::exists(p)) << src;
    std::string e;
    if (src.size() > 4 && src.substr(src.size() - 4) == ".gif") {
      std::vector<spot::render::Image> frames;
      EXPECT_TRUE(spot::render::ReadGif(p, &frames, &e)) << e;
      EXPECT_EQ(frames.size(), 41u) << "8 s at 5 fps";
    } else {
      spot::render::Image im;
      EXPECT_TRUE(spot::render::ReadPng(p, &im, &e)) << e;
    }
    ++images;
  }
  EXPECT_GE(images, 2);
  for (const std::string& href : Links(html, "href")) EXPECT_TRUE(fs::exists(out + "/" + href)) << href;

  ExpectScreenshotNotBlank(chromium, page, out + "/../shot.png", "profile2");
}

// Kill the runner (SIGKILL) mid-campaign, resume: still exactly the failed trials' traces, no
// partial files (the fake trial function: deterministic outcomes, FAKE_SLEEP_MS per trial).
TEST(TraceFailures, KillAndResumeKeepExactlyTheFailedTrialsTraces) {
  const std::string d = Tmp("resume");
  const std::string sc = d + "/s.yaml";
  std::ofstream(sc) << "name: fakeresume\nobstacles: {counts: [5]}\ncampaign: {methods: [fake], trials: 24, seed: 3}\n";
  for (int round = 0; round < 2; ++round) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      const int devnull = ::open("/dev/null", O_WRONLY);
      ::dup2(devnull, 1), ::dup2(devnull, 2);
      ::setenv("FAKE_SLEEP_MS", "120", 1);
      std::vector<std::string> a = {SPOTSIM_FAKE, "run", "--scenario", sc, "--jobs", "2", "--trace", "failures",
                                    "--progress", "never", "--out", d + "/o"};
      if (round > 0) a.push_back("--resume");
      std::vector<char*> argv;
      for (auto& x : a) argv.push_back(x.data());
      argv.push_back(nullptr);
      ::execv(SPOTSIM_FAKE, argv.data());
      ::_exit(127);
    }
    ::usleep(round == 0 ? 700000 : 500000);
    ::kill(pid, SIGKILL);
    int st = 0;
    ::waitpid(pid, &st, 0);
  }
  const Result r = RunTool(SPOTSIM_FAKE, {"run", "--scenario", sc, "--jobs", "2", "--trace", "failures", "--progress",
                                          "never", "--resume", "--out", d + "/o"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(Rows(d + "/o").size(), 24u);
  const std::set<std::string> want = FailedTraceNames(d + "/o");
  ASSERT_FALSE(want.empty());
  EXPECT_EQ(FilesIn(d + "/o/traces"), want);
}

// trials.csv is read by header name; Table II shows the flown maxima as `spotsim table` does:
// the largest over all trials of the cell with the method's cap in brackets, flagged above 1.15x.
TEST_F(Campaign, TableIIShowsTheFlownMaximaWithCapsAndTrackingShareAsTable) {
  const std::string d = Tmp("maxima") + "/c";
  fs::create_directories(d);
  std::istringstream in(Slurp(*dir_ + "/trials.csv"));
  std::ofstream out(d + "/trials.csv");
  std::string line;
  std::getline(in, line);
  // This build's trials.csv already has the appended columns (from max_speed_mps on): drop them
  // and write the first three again with chosen values.
  const std::string appended = ",max_speed_mps,max_accel_mps2,cell";
  const std::size_t from = line.find(",max_speed_mps,");
  const int trailing = from == std::string::npos
                           ? 0
                           : static_cast<int>(std::count(line.begin() + static_cast<long>(from), line.end(), ','));
  auto strip = [&](std::string s) {
    for (int k = 0; k < trailing; ++k) s.erase(s.rfind(','));  // the appended fields hold no commas
    return s;
  };
  out << strip(line) << appended << "\n";
  const auto rows = Rows(*dir_);
  std::map<int, std::pair<double, double>> maxima;  // obstacles -> (speed, accel) over all trials
  for (std::size_t i = 0; std::getline(in, line); ++i) {
    const double v = 0.5 + 0.25 * static_cast<double>(i), a = 1.0 + static_cast<double>(i);
    out << strip(line) << "," << v << "," << a << ",\n";
    auto& m = maxima[rows[i].obstacles];
    m.first = std::max(m.first, v);
    m.second = std::max(m.second, a);
  }
  out.close();
  const Result r = RunTool(kSpotsim, {"report", d, "--max-clips", "0"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string html = Slurp(d + "/report/index.html");
  EXPECT_NE(html.find("flown max speed"), std::string::npos);
  ASSERT_EQ(maxima.size(), 2u);
  const Result table = RunTool(kSpotsim, {"table", d});
  ASSERT_EQ(table.exit_code, 0);
  for (const auto& [obstacles, m] : maxima) {
    // straight's caps: 1 m/s, 2 m/s^2 (bench/loop's registration, as `spotsim table` shows them).
    char speed[64], accel[64];
    std::snprintf(speed, sizeof speed, "%.2f [1]", m.first);
    std::snprintf(accel, sizeof accel, "%.2f [2]", m.second);
    EXPECT_NE(table.out.find(speed), std::string::npos) << table.out;
    EXPECT_NE(html.find(std::string("<td>") + speed + "</td>"), std::string::npos) << obstacles << ": " << speed;
    // The 1.15x flag is gone (issue 23): the cell shows the share of failures caused by tracking.
    EXPECT_NE(html.find(std::string("<td>") + accel + "</td>"), std::string::npos) << obstacles << ": " << accel;
    EXPECT_EQ(html.find("ABOVE 1.15x CAP"), std::string::npos);
  }
  EXPECT_NE(html.find("<th>tracking failures</th>"), std::string::npos);
}

TEST(Report, RetraceCommandSelectsExactlyTheTrial) {
  EXPECT_EQ(spot::report::RetraceCommand("spotsim", "scenarios/paper.yaml", "spot", 20, 7, "1", "o"),
            "spotsim run --scenario scenarios/paper.yaml --method spot --obstacles 20 --trials 8 --shard 7/8 "
            "--seed 1 --trace --out o");
}

TEST(Report, FailedTrialsWithoutTracesCarryARetraceCommandThatReproducesThem) {
  const std::string d = Tmp("notrace");
  const std::string sc = kSource + "/scenarios/paper.yaml";
  Result r = RunTool(kSpotsim, {"run", "--scenario", sc, "--method", "straight", "--obstacles", "30", "--trials", "2",
                            "--progress", "never", "--out", d + "/c"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunTool(kSpotsim, {"report", d + "/c"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string html = Slurp(d + "/c/report/index.html");
  spot::bench::TrialRecord failed;
  bool any = false;
  for (const auto& row : Rows(d + "/c"))
    if (row.outcome != spot::bench::Outcome::kSuccess && !any) failed = row, any = true;
  ASSERT_TRUE(any);
  const std::string cmd = spot::report::RetraceCommand("build/bin/spotsim", sc, "straight", 30, failed.trial, "1",
                                                       "retrace/straight-30-" + std::to_string(failed.trial));
  ASSERT_NE(html.find(cmd), std::string::npos) << html;
  // Run it (with this build's spotsim, out under the temp folder): the same row, now with a trace.
  std::vector<std::string> args;
  std::istringstream ss(cmd);
  for (std::string w; ss >> w;) args.push_back(w);
  args.erase(args.begin());  // the binary
  args.back() = d + "/retrace";
  args.push_back("--progress");
  args.push_back("never");
  r = RunTool(kSpotsim, args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto again = Rows(d + "/retrace");
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(spot::campaign::DeterministicRow(again[0]), spot::campaign::DeterministicRow(failed));
  EXPECT_TRUE(fs::exists(spot::campaign::TracePath(d + "/retrace", "straight", 30, failed.trial)));
}

// `spotsim table DIR --format csv` as (cell, method, obstacles, table/metric) -> (value, n).
std::map<std::tuple<std::string, std::string, int, std::string>, std::pair<double, int>> TableCsv(const std::string& dir) {
  const Result t = RunTool(kSpotsim, {"table", dir, "--format", "csv"});
  EXPECT_EQ(t.exit_code, 0) << t.err;
  spot::report::CsvTable csv;
  std::string e;
  EXPECT_TRUE(spot::report::ParseCsv(t.out, &csv, &e)) << e;
  std::map<std::tuple<std::string, std::string, int, std::string>, std::pair<double, int>> m;
  for (const auto& r : csv.rows)
    m[{r[6], r[1], std::stoi(r[2]), r[0] + "/" + r[3]}] = {std::stod(r[4]), std::stoi(r[5])};
  return m;
}

std::string F1(const char* fmt, double v) {
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

// The <td> texts of a table row starting at `at`.
std::vector<std::string> RowCells(const std::string& html, std::size_t at) {
  const std::size_t end = html.find("</tr>", at);
  std::vector<std::string> cells;
  const std::regex td("<td[^>]*>(.*?)</td>");
  const std::string row = html.substr(at, end - at);
  for (auto it = std::sregex_iterator(row.begin(), row.end(), td); it != std::sregex_iterator(); ++it)
    cells.push_back((*it)[1]);
  return cells;
}

// A sweep of two cells with other outcomes (a time limit too short to arrive in one), names with
// a space (cartesian cells): every cell's Table I, breakdown and Table II on the page equal
// `spotsim table`'s numbers for that cell; every id is unique; the page opens in Chromium with
// the gallery's cell headings, and a screenshot is not blank.
TEST(Report, SweepReportHasEveryCellsOwnTablesUniqueIdsAndCellHeadings) {
  const std::string d = Tmp("sweep");
  std::ofstream(d + "/s.yaml") << Slurp(kSource + "/scenarios/smoke.yaml")
                               << "  sweep:\n    time_limit_s: [8, 40]\n    goal_tolerance_m: [1.0]\n";
  Result r = RunTool(kSpotsim, {"run", "--scenario", d + "/s.yaml", "--obstacles", "0,10", "--trials", "3", "--jobs", "2",
                                "--progress", "never", "--out", d + "/c"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunTool(kSpotsim, {"report", d + "/c", "--max-clips", "0"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string html = Slurp(d + "/c/report/index.html");
  const auto table = TableCsv(d + "/c");
  std::set<std::string> cells;
  for (const auto& [k, v] : table) cells.insert(std::get<0>(k));
  ASSERT_EQ(cells.size(), 2u);
  // The two cells differ (else a page showing one cell twice would pass).
  std::set<double> rates;
  for (const auto& [k, v] : table)
    if (std::get<3>(k) == "I/success_pct") rates.insert(v.first);
  EXPECT_GT(rates.size(), 1u);
  int t1 = 0, fb = 0, t2 = 0;
  for (const auto& [k, v] : table) {
    const auto& [cell, method, obstacles, metric] = k;
    const std::string attrs = "data-cell=\"" + cell + "\" data-method=\"" + method + "\" data-obstacles=\"" +
                              std::to_string(obstacles) + "\">";
    if (metric == "I/success_pct") {
      const auto lo = table.at({cell, method, obstacles, "I/wilson_lo_pct"}).first;
      const auto hi = table.at({cell, method, obstacles, "I/wilson_hi_pct"}).first;
      const std::string want = "<td class=\"t1\" " + attrs + F1("%.1f", v.first) + " [" + F1("%.1f", lo) + ", " +
                               F1("%.1f", hi) + "] n=" + std::to_string(v.second) + "</td>";
      EXPECT_NE(html.find(want), std::string::npos) << want;
      ++t1;
      // The breakdown row: every outcome column, equal to the table's, adding up to n.
      const std::size_t at = html.find("<tr class=\"fb\" " + attrs);
      ASSERT_NE(at, std::string::npos) << attrs;
      const std::vector<std::string> row = RowCells(html, at);
      ASSERT_EQ(row.size(), 18u);  // method, obstacles, n, success, 6 outcomes, 8 causes
      int sum = std::stoi(row[3]);
      const char* outcomes[] = {"collision_dynamic", "collision_static", "collision_ground", "timeout", "out_of_bounds", "error"};
      for (int i = 0; i < 6; ++i) {
        EXPECT_EQ(std::stoi(row[4 + i]), std::lround(table.at({cell, method, obstacles, std::string("failures/") + outcomes[i]}).first))
            << cell << " " << outcomes[i];
        sum += std::stoi(row[4 + i]);
      }
      EXPECT_EQ(sum, v.second);
      EXPECT_EQ(std::stoi(row[2]), v.second);
      // The same failures by cause, equal to the table's, adding up to the failures.
      const char* causes[] = {"planner", "tracking", "prediction", "perception", "deadlock", "bounds", "error", "unattributed"};
      int failures = 0;
      for (int i = 0; i < 8; ++i) {
        EXPECT_EQ(std::stoi(row[10 + i]),
                  std::lround(table.at({cell, method, obstacles, std::string("failures/cause_") + causes[i]}).first))
            << cell << " " << causes[i];
        failures += std::stoi(row[10 + i]);
      }
      EXPECT_EQ(failures, v.second - std::stoi(row[3]));
      ++fb;
      // Table II: a row for every cell, successes or not.
      const std::size_t at2 = html.find("<tr class=\"t2\" " + attrs);
      ASSERT_NE(at2, std::string::npos) << attrs;
      const std::vector<std::string> row2 = RowCells(html, at2);
      const auto len = table.find({cell, method, obstacles, "II/length_m_mean"});
      if (len == table.end()) {
        EXPECT_EQ(row2[2], "0");
        EXPECT_EQ(row2[3], "-");
      } else {
        EXPECT_EQ(row2[2], std::to_string(len->second.second));
        EXPECT_EQ(row2[3], F1("%.2f", len->second.first) + " / " +
                               F1("%.2f", table.at({cell, method, obstacles, "II/length_m_median"}).first));
      }
      ++t2;
    }
  }
  EXPECT_EQ(t1, 4);  // 2 cells x 2 counts
  EXPECT_EQ(fb, 4);
  EXPECT_EQ(t2, 4);
  // Every outcome column in each cell's breakdown header; the cell named in its headings.
  std::size_t n_oob = 0;
  for (std::size_t at = html.find("<th>out of bounds</th>"); at != std::string::npos; at = html.find("<th>out of bounds</th>", at + 1)) ++n_oob;
  EXPECT_EQ(n_oob, 2u);
  for (const std::string& c : cells) {
    EXPECT_NE(html.find(">Cell " + c + "</h2>"), std::string::npos) << c;
    EXPECT_NE(html.find("Table I: success rate (%) (cell " + c + ")"), std::string::npos) << c;
    EXPECT_NE(html.find("Failure breakdown (cell " + c + ")"), std::string::npos) << c;
  }
  // Ids unique.
  std::map<std::string, int> ids;
  for (const std::string& id : Links(html, "id")) ++ids[id];
  for (const auto& [id, n] : ids) EXPECT_EQ(n, 1) << id;
  EXPECT_GT(ids.size(), 10u);
  // Every failure in the gallery, under its cell's heading, named with its cell.
  int failures = 0;
  for (const auto& row : Rows(d + "/c")) failures += row.outcome != spot::bench::Outcome::kSuccess;
  std::size_t entries = 0;
  for (std::size_t at = html.find("class=\"fail\""); at != std::string::npos; at = html.find("class=\"fail\"", at + 1)) ++entries;
  EXPECT_EQ(entries, static_cast<std::size_t>(failures));
  ASSERT_GT(failures, 0);

  // In Chromium: the DOM has the gallery's cell headings; a screenshot is not blank.
  const std::string chromium = Chromium();
  ASSERT_FALSE(chromium.empty()) << "chromium-headless-shell is not installed (scripts/setup installs it)";
  std::vector<std::string> args = ChromiumArgs(Tmp("profile3"));
  args.push_back("--dump-dom");
  args.push_back("file://" + fs::absolute(d + "/c/report/index.html").string());
  const Result dom = RunTool(chromium, args);
  ASSERT_EQ(dom.exit_code, 0) << dom.err;
  std::set<std::string> gallery_cells;
  const std::regex heading("<h3 class=\"gallery-cell\" id=\"[^\"]+\">Cell ([^<]+)</h3>");
  for (auto it = std::sregex_iterator(dom.out.begin(), dom.out.end(), heading); it != std::sregex_iterator(); ++it)
    gallery_cells.insert((*it)[1]);
  std::set<std::string> failing_cells;
  for (const auto& row : Rows(d + "/c"))
    if (row.outcome != spot::bench::Outcome::kSuccess) failing_cells.insert(row.cell);
  EXPECT_EQ(gallery_cells, failing_cells);
  ExpectScreenshotNotBlank(chromium, d + "/c/report/index.html", d + "/shot.png", "profile4");
}

// The comparison section: one row per (method pair, count) as `spotsim compare` has them, and
// every discordant trial linked to the gallery entry of each side that failed it.
TEST(Report, ComparisonSectionLinksEveryDiscordantTrialToItsGalleryEntry) {
  const std::string d = Tmp("pairs");
  Result r = RunTool(SPOTSIM_PAIRS, {"run", "--scenario", kSource + "/scenarios/smoke.yaml", "--method", "base,alt",
                                     "--obstacles", "5,10", "--trials", "12", "--progress", "never", "--out", d + "/c"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunTool(SPOTSIM_PAIRS, {"report", d + "/c", "--max-clips", "0"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string html = Slurp(d + "/c/report/index.html");
  const Result c = RunTool(SPOTSIM_PAIRS, {"compare", d + "/c", "--format", "json"});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  const nlohmann::json j = nlohmann::json::parse(c.out);
  std::size_t rows = 0;
  for (std::size_t at = html.find("<tr class=\"cmp\""); at != std::string::npos; at = html.find("<tr class=\"cmp\"", at + 1)) ++rows;
  EXPECT_EQ(rows, j["comparisons"].size());
  std::size_t failing_sides = 0;
  for (const auto& k : j["comparisons"])
    for (const auto& t : k["discordant"]) failing_sides += (t["a"] != "success") + (t["b"] != "success");
  ASSERT_GT(failing_sides, 0u);
  std::set<std::string> ids;
  for (const std::string& id : Links(html, "id")) ids.insert(id);
  std::size_t links = 0;
  const std::regex disc("<a class=\"disc\" href=\"#([^\"]+)\">");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), disc); it != std::sregex_iterator(); ++it) {
    EXPECT_TRUE(ids.count((*it)[1])) << (*it)[1];
    ++links;
  }
  EXPECT_EQ(links, failing_sides);
}

// A figures script that fails is reported (on the log and on the page), not swallowed.
TEST_F(Campaign, AFailingFiguresScriptIsAVisibleWarning) {
  const std::string d = Tmp("figfail");
  fs::create_directories(d + "/c");
  fs::copy_file(*dir_ + "/trials.csv", d + "/c/trials.csv");
  std::ofstream(d + "/fail.py") << "import sys\nsys.exit('figures: needs matplotlib (test)')\n";
  spot::report::ReportRequest rq;
  rq.dir = d + "/c";
  rq.max_clips = 0;
  rq.figures_script = d + "/fail.py";
  std::ostringstream log, err;
  ASSERT_EQ(spot::report::WriteReport(rq, log, err), 0) << err.str();
  EXPECT_NE(log.str().find("warning"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("needs matplotlib (test)"), std::string::npos) << log.str();
  const std::string html = Slurp(d + "/c/report/index.html");
  EXPECT_NE(html.find("<strong>Warning:</strong>"), std::string::npos);
  EXPECT_NE(html.find("needs matplotlib (test)"), std::string::npos);
}

}  // namespace
