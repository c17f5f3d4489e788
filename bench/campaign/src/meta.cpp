#include "spot/campaign/meta.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <set>
#include <sstream>

#include "spot/scenario/scenario_io.hpp"

namespace spot::campaign {

namespace {

// Run a shell command and return its first output line ("" on failure).
std::string FirstLine(const std::string& cmd) {
  FILE* f = ::popen(cmd.c_str(), "r");
  if (!f) return "";
  char buf[256];
  std::string out;
  if (std::fgets(buf, sizeof buf, f)) out = buf;
  const int rc = ::pclose(f);
  if (rc != 0) return "";
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string Vec(const Vec3& v) { return "[" + Num(v.x()) + ", " + Num(v.y()) + ", " + Num(v.z()) + "]"; }

std::string Range(const scenario::UniformRange& r) { return "[" + Num(r.lo) + ", " + Num(r.hi) + "]"; }

std::string Bool(bool b) { return b ? "true" : "false"; }

}  // namespace

std::string GitRevision() {
#ifdef SPOT_SOURCE_DIR
  const std::string dir = SPOT_SOURCE_DIR;
#else
  const std::string dir = ".";
#endif
  const std::string q = "'" + dir + "'";
  std::string rev = FirstLine("git -C " + q + " rev-parse HEAD 2>/dev/null");
  if (rev.empty()) rev = FirstLine("git rev-parse HEAD 2>/dev/null");
  if (rev.empty()) return "unknown";
  const std::string dirty = FirstLine("git -C " + q + " status --porcelain --untracked-files=no 2>/dev/null | head -1");
  return dirty.empty() ? rev : rev + "-dirty";
}

std::string CompilerVersion() {
#ifdef __VERSION__
  return __VERSION__;
#else
  return "unknown";
#endif
}

std::string HostName() {
  char buf[256] = {0};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  ::gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string JsonString(const std::string& s) {
  std::string o = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\r': o += "\\r"; break;
      case '\t': o += "\\t"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          o += buf;
        } else {
          o += static_cast<char>(c);
        }
    }
  }
  return o + "\"";
}

std::string MetaJson(const PreparedCampaign& p, const std::string& start_utc, const std::string& end_utc,
                     const RunSummary* summary) {
  const scenario::ScenarioSpec& s = *p.spec;
  const RunOptions& o = p.options;
  std::ostringstream j;
  j << "{\n";
  j << "  \"tool\": \"spotsim run\",\n";
  j << "  \"argv\": [";
  for (std::size_t i = 0; i < o.argv.size(); ++i) j << (i ? ", " : "") << JsonString(o.argv[i]);
  j << "],\n";
  j << "  \"scenario_file\": " << JsonString(s.source_file) << ",\n";
  j << "  \"scenario\": {\n";
  j << "    \"name\": " << JsonString(s.name) << ",\n";
  j << "    \"arena\": {\"lo\": " << Vec(s.arena.lo) << ", \"hi\": " << Vec(s.arena.hi) << "},\n";
  j << "    \"start\": " << Vec(s.start) << ", \"goal\": " << Vec(s.goal) << ",\n";
  j << "    \"goal_tolerance_m\": " << Num(s.goal_tolerance_m) << ", \"time_limit_s\": " << Num(s.time_limit_s)
    << ", \"ground_z_m\": " << Num(s.ground_z_m) << ",\n";
  const scenario::ObstacleSpec& ob = s.obstacles;
  j << "    \"obstacles\": {\"counts\": [";
  for (std::size_t i = 0; i < ob.counts.size(); ++i) j << (i ? ", " : "") << ob.counts[i];
  j << "], \"diameter_m\": " << Range(ob.diameter_m) << ", \"height_m\": " << Num(ob.height_m)
    << ", \"velocity_model\": " << JsonString(scenario::to_string(ob.velocity_model))
    << ", \"speed_mps\": " << Range(ob.speed_mps) << ", \"axis_velocity_mps\": " << Range(ob.axis_velocity_mps)
    << ", \"clear_of_start_goal_m\": " << Num(ob.clear_of_start_goal_m) << ", \"min_gap_m\": " << Num(ob.min_gap_m)
    << ", \"max_spawn_attempts\": " << ob.max_spawn_attempts << "},\n";
  const scenario::VehicleSpec& v = s.vehicle;
  j << "    \"vehicle\": {\"collision_radius_m\": " << Num(v.collision_radius_m) << ", \"collision_height_m\": "
    << Num(v.collision_height_m) << ", \"thrust_to_weight\": " << Num(v.thrust_to_weight) << ", \"drag\": "
    << Bool(v.drag) << ", \"ground_effect\": " << Bool(v.ground_effect) << ", \"physics_hz\": " << Num(v.physics_hz)
    << ", \"control_hz\": " << Num(v.control_hz) << "},\n";
  const scenario::SensorSpec& se = s.sensor;
  j << "    \"sensor\": {\"kind\": " << JsonString(scenario::to_string(se.kind)) << ", \"range_m\": " << Num(se.range_m)
    << ", \"rate_hz\": " << Num(se.rate_hz) << ", \"mount_height_m\": " << Num(se.mount_height_m)
    << ", \"lidar_horizontal_rays\": " << se.lidar_horizontal_rays << ", \"lidar_vertical_rays\": "
    << se.lidar_vertical_rays << ", \"lidar_elevation_half_deg\": " << Num(se.lidar_elevation_half_deg)
    << ", \"depth_fov_h_deg\": " << Num(se.depth_fov_h_deg) << ", \"depth_fov_v_deg\": " << Num(se.depth_fov_v_deg)
    << ", \"depth_width_px\": " << se.depth_width_px << ", \"depth_height_px\": " << se.depth_height_px
    << ", \"yaw_follows_motion\": " << Bool(se.yaw_follows_motion) << "},\n";
  const scenario::TrackerSpec& t = s.tracker;
  j << "    \"tracker\": {\"range_m\": " << Num(t.range_m) << ", \"box_margin_m\": " << Num(t.box_margin_m)
    << ", \"position_sigma_m\": " << Num(t.position_sigma_m) << ", \"velocity_sigma_mps\": "
    << Num(t.velocity_sigma_mps) << ", \"dropout_probability\": " << Num(t.dropout_probability) << "},\n";
  const scenario::PlanningSpec& pl = s.planning;
  j << "    \"planning\": {\"z_min_m\": " << Num(pl.z_min_m) << ", \"z_max_m\": " << Num(pl.z_max_m)
    << ", \"xy_margin_m\": " << Num(pl.xy_margin_m) << ", \"latency_model\": "
    << JsonString(scenario::to_string(pl.latency_model)) << ", \"latency_s\": " << Num(pl.latency_s) << "}\n";
  j << "  },\n";
  j << "  \"campaign\": {\"methods\": [";
  for (std::size_t i = 0; i < s.campaign.methods.size(); ++i) {
    const scenario::MethodSpec& m = s.campaign.methods[i];
    j << (i ? ", " : "") << "{\"name\": " << JsonString(m.name) << ", \"options\": {";
    bool first = true;
    for (const auto& [k, ov] : m.options) {
      j << (first ? "" : ", ") << JsonString(k) << ": ";
      first = false;
      if (const double* d = std::get_if<double>(&ov.value)) j << Num(*d);
      else if (const bool* b = std::get_if<bool>(&ov.value)) j << Bool(*b);
      else j << JsonString(std::get<std::string>(ov.value));
    }
    j << "}}";
  }
  j << "], \"trials\": " << s.campaign.trials << ", \"seed\": " << s.campaign.seed << "},\n";
  j << "  \"run\": {\"out\": " << JsonString(o.out_dir) << ", \"jobs\": " << o.jobs << ", \"shard\": \""
    << o.shard.index << "/" << o.shard.count << "\", \"resume\": " << Bool(o.resume) << ", \"trace\": "
    << Bool(o.trace) << ", \"watchdog_s\": " << Num(p.watchdog_s) << ", \"isolate\": " << Bool(o.isolate)
    << ", \"trials_in_campaign\": " << p.all.size() << ", \"trials_to_run\": " << p.todo.size() << "},\n";
  j << "  \"trial_seeds\": [";
  std::set<std::pair<int, int>> seen;
  bool first = true;
  for (const PlannedTrial& t2 : p.all) {
    if (!seen.insert({t2.obstacles, t2.trial}).second) continue;
    j << (first ? "\n    " : ",\n    ") << "{\"obstacles\": " << t2.obstacles << ", \"trial\": " << t2.trial
      << ", \"seed\": " << t2.seed << "}";
    first = false;
  }
  j << "\n  ],\n";
  j << "  \"git_revision\": " << JsonString(p.git_revision.empty() ? GitRevision() : p.git_revision) << ",\n";
  j << "  \"compiler\": " << JsonString(CompilerVersion()) << ",\n";
  j << "  \"host\": " << JsonString(HostName()) << ",\n";
  j << "  \"start_utc\": " << JsonString(start_utc) << ",\n";
  j << "  \"end_utc\": " << (end_utc.empty() ? "null" : JsonString(end_utc));
  if (summary) {
    j << ",\n  \"summary\": {\"planned\": " << summary->planned << ", \"skipped_resumed\": " << summary->skipped
      << ", \"ran\": " << summary->ran << ", \"success\": " << summary->success << ", \"errors\": "
      << summary->errors << ", \"wall_s\": " << Num(summary->wall_s) << "}";
  }
  // Traces (issue 15): which were kept, where, and how much disk they take (at the end).
  j << ",\n  \"traces\": {\"mode\": \"" << (!o.trace ? "off" : o.trace_failures_only ? "failures" : "all")
    << "\", \"dir\": " << (o.trace ? JsonString(o.out_dir + "/traces") : "null");
  if (summary) j << ", \"files\": " << summary->trace_files << ", \"bytes\": " << summary->trace_bytes;
  j << "}";
  j << "\n}\n";
  return j.str();
}

bool WriteFileAtomic(const std::string& path, const std::string& text, std::string* error) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    *error = tmp + ": " + std::strerror(errno);
    return false;
  }
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      *error = tmp + ": " + std::strerror(errno);
      ::close(fd);
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  ::fsync(fd);
  ::close(fd);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    *error = path + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

}  // namespace spot::campaign
