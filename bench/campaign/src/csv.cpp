#include "spot/campaign/csv.hpp"

#include "spot/bench/number_text.hpp"
#include "spot/campaign/meta.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

namespace spot::campaign {

using bench::CollisionWith;
using bench::FailureCause;
using bench::Outcome;
using bench::TrialRecord;

namespace {

// Fixed decimals, -0 printed as 0, locale-independent (bench/number_text.hpp).
std::string Fixed(double v, int decimals) { return bench::FixedText(v, decimals); }

std::string Quote(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += "\"\"";
    else if (c == '\n' || c == '\r') q += ' ';
    else q += c;
  }
  return q + "\"";
}

// A field written bare unless it needs quotes (RFC 4180: a comma or a quote); a line end becomes
// a space, as in a quoted field. Names the benchmark writes never need either (scenario and method
// names are plain, scenarios/ checks them), so their rows are as before; a row read from elsewhere
// prints back to one line that parses and prints the same again.
std::string BareOrQuoted(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  std::replace(s.begin(), s.end(), '\r', ' ');
  return s.find_first_of(",\"") == std::string::npos ? s : Quote(s);
}

// Split one CSV line into fields (RFC 4180 quoting, no embedded newlines).
bool SplitCsv(const std::string& line, std::vector<std::string>* fields) {
  fields->clear();
  std::string cur;
  bool quoted = false, was_quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          cur += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        cur += c;
      }
    } else if (c == '"') {
      if (!cur.empty() || was_quoted) return false;
      quoted = was_quoted = true;
    } else if (c == ',') {
      fields->push_back(cur);
      cur.clear();
      was_quoted = false;
    } else {
      if (was_quoted) return false;
      cur += c;
    }
  }
  if (quoted) return false;
  fields->push_back(cur);
  return true;
}

// std::from_chars (locale-independent, whole field): bench/number_text.hpp.
bool ToInt(const std::string& s, int* out) { return bench::ParseInt(s, out); }
bool ToU64(const std::string& s, std::uint64_t* out) { return bench::ParseU64(s, out); }
bool ToDouble(const std::string& s, double* out) { return bench::ParseDouble(s, out); }

}  // namespace

const std::vector<std::string>& TrialCsvColumns() {
  static const std::vector<std::string> kColumns = {
      "scenario", "method", "obstacles", "trial", "seed", "outcome", "collision_with",
      "path_length_m", "flight_time_s", "replans", "backups", "min_clearance_m", "plan_calls",
      "plan_ms_median", "plan_ms_max", "wall_s", "message", "max_speed_mps", "max_accel_mps2", "cell",
      "failure_cause", "max_tracking_error_m", "rms_tracking_error_m"};
  return kColumns;
}

namespace {
// Columns of the first schema (before the flown maxima and the sweep cell were appended) and of
// the second (before the failure cause and the tracking errors): files written then are still
// read, the later columns taking their defaults (the cause then follows from the outcome).
constexpr std::size_t kFirstSchemaColumns = 17;
constexpr std::size_t kSecondSchemaColumns = 20;

bool ParseFailureCause(const std::string& s, FailureCause* out) {
  if (s.empty()) {
    *out = FailureCause::kNone;
    return true;
  }
  for (FailureCause c : bench::kFailureCauses) {
    if (s == bench::to_string(c)) {
      *out = c;
      return true;
    }
  }
  return false;
}
}  // namespace

std::string TrialCsvHeader() {
  std::string h;
  for (const std::string& c : TrialCsvColumns()) h += (h.empty() ? "" : ",") + c;
  return h + "\n";
}

std::string FailureCauseText(const TrialRecord& r) {
  if (r.outcome == Outcome::kSuccess) return "";
  if (r.failure_cause != FailureCause::kNone) return bench::to_string(r.failure_cause);
  return r.outcome == Outcome::kCollision ? "" : bench::to_string(bench::CauseOfOutcome(r.outcome));
}

std::string FormatTrialRow(const TrialRecord& r) {
  std::ostringstream s;
  s << BareOrQuoted(r.scenario) << ',' << BareOrQuoted(r.method) << ',' << r.obstacles << ',' << r.trial << ',' << r.seed << ','
    << bench::to_string(r.outcome) << ',' << bench::to_string(r.collision_with) << ','
    << Fixed(r.path_length_m, 6) << ',' << Fixed(r.flight_time_s, 6) << ',' << r.replans << ','
    << r.backups << ',' << Fixed(r.min_clearance_m, 6) << ',' << r.plan_calls << ','
    << Fixed(r.plan_ms_median, 3) << ',' << Fixed(r.plan_ms_max, 3) << ',' << Fixed(r.wall_s, 3)
    << ',' << Quote(r.message) << ',' << Fixed(r.max_speed_mps, 6) << ',' << Fixed(r.max_accel_mps2, 6) << ','
    << Quote(r.cell) << ',' << FailureCauseText(r) << ',' << Fixed(r.max_tracking_error_m, 6) << ','
    << Fixed(r.rms_tracking_error_m, 6) << '\n';
  return s.str();
}

bool ParseOutcome(const std::string& s, Outcome* out) {
  for (Outcome o : {Outcome::kSuccess, Outcome::kCollision, Outcome::kTimeout, Outcome::kError, Outcome::kOutOfBounds}) {
    if (s == bench::to_string(o)) {
      *out = o;
      return true;
    }
  }
  return false;
}

bool ParseCollisionWith(const std::string& s, CollisionWith* out) {
  for (CollisionWith c : {CollisionWith::kNone, CollisionWith::kDynamic, CollisionWith::kStatic,
                          CollisionWith::kGround}) {
    if (s == bench::to_string(c)) {
      *out = c;
      return true;
    }
  }
  return false;
}

namespace {

// Every value read back is checked by its column: the message names the column and what it
// should hold. Non-finite numbers are refused (a table would average them silently), except
// min_clearance_m = inf, the honest value of a flight that never had an obstacle.
class RowFields {
 public:
  explicit RowFields(const std::vector<std::string>& f) : f_(f) {}
  bool Int(std::size_t i, int* out) { return Check(i, ToInt(f_[i], out), "an integer"); }
  bool U64(std::size_t i, std::uint64_t* out) { return Check(i, ToU64(f_[i], out), "an unsigned 64-bit integer"); }
  bool Real(std::size_t i, double* out, bool allow_plus_inf = false) {
    if (!Check(i, ToDouble(f_[i], out), "a number")) return false;
    const bool ok = std::isfinite(*out) || (allow_plus_inf && std::isinf(*out) && *out > 0);
    return Check(i, ok, allow_plus_inf ? "a finite number or inf" : "a finite number");
  }
  bool Outcome(std::size_t i, bench::Outcome* out) {
    return Check(i, ParseOutcome(f_[i], out), "success, collision, timeout, error or out_of_bounds");
  }
  bool Collision(std::size_t i, bench::CollisionWith* out) {
    return Check(i, ParseCollisionWith(f_[i], out), "none, dynamic, static or ground");
  }
  bool Cause(std::size_t i, bench::FailureCause* out) {
    return Check(i, ParseFailureCause(f_[i], out),
                 "empty, planner, tracking, prediction, perception, deadlock, bounds or error");
  }
  const std::string& error() const { return error_; }

 private:
  bool Check(std::size_t i, bool ok, const char* what) {
    if (!ok && error_.empty())
      error_ = "column " + TrialCsvColumns()[i] + ": '" + f_[i] + "' is not " + what;
    return ok;
  }
  const std::vector<std::string>& f_;
  std::string error_;
};

}  // namespace

bool ParseTrialRow(const std::string& line, TrialRecord* out, std::string* error) {
  if (!line.empty() && line.back() == '\r') {
    *error = "the line ends in CR LF (a Windows line end); trials.csv lines end in LF alone "
             "(convert the file, e.g. sed -i 's/\\r$//' trials.csv)";
    return false;
  }
  std::vector<std::string> f;
  if (!SplitCsv(line, &f)) {
    *error = "bad CSV quoting";
    return false;
  }
  // A row of the first schema (17 columns), of the second (20) or of the current one.
  if (f.size() != kFirstSchemaColumns && f.size() != kSecondSchemaColumns && f.size() < TrialCsvColumns().size()) {
    *error = "expected " + std::to_string(TrialCsvColumns().size()) + " columns, got " +
             std::to_string(f.size());
    return false;
  }
  TrialRecord r;
  r.scenario = f[0];
  r.method = f[1];
  RowFields v(f);
  bool ok = v.Int(2, &r.obstacles) && v.Int(3, &r.trial) && v.U64(4, &r.seed) && v.Outcome(5, &r.outcome) &&
            v.Collision(6, &r.collision_with) && v.Real(7, &r.path_length_m) && v.Real(8, &r.flight_time_s) &&
            v.Int(9, &r.replans) && v.Int(10, &r.backups) && v.Real(11, &r.min_clearance_m, true) &&
            v.Int(12, &r.plan_calls) && v.Real(13, &r.plan_ms_median) && v.Real(14, &r.plan_ms_max) &&
            v.Real(15, &r.wall_s);
  r.message = f[16];
  if (ok && f.size() > kFirstSchemaColumns) {
    ok = v.Real(17, &r.max_speed_mps) && v.Real(18, &r.max_accel_mps2);
    r.cell = f[19];
  }
  if (ok && f.size() > kSecondSchemaColumns) {
    ok = v.Cause(20, &r.failure_cause) && v.Real(21, &r.max_tracking_error_m) && v.Real(22, &r.rms_tracking_error_m);
  } else if (ok && r.outcome != Outcome::kCollision) {
    r.failure_cause = bench::CauseOfOutcome(r.outcome);  // a collision's cause is unknown here
  }
  if (!ok) {
    *error = v.error();
    return false;
  }
  *out = std::move(r);
  return true;
}

bool ReadTrialsCsv(const std::string& path, std::vector<TrialRecord>* rows, std::string* error,
                   long* torn_tail_bytes) {
  Diagnostic d;
  if (ReadTrialsCsv(path, rows, &d, torn_tail_bytes)) return true;
  *error = d.mark.line > 0 ? FormatDiagnostic(d) : path + ": " + d.message;
  return false;
}

bool ReadTrialsCsv(const std::string& path, std::vector<TrialRecord>* rows, Diagnostic* error,
                   long* torn_tail_bytes) {
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    *error = Diagnostic{SourceMark{path, 0, 0}, "", S_ISDIR(st.st_mode) ? "is a folder, not a file" : "is not a regular file"};
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = Diagnostic{SourceMark{path, 0, 0}, "", "cannot open"};
    return false;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::size_t complete = text.rfind('\n');
  complete = complete == std::string::npos ? 0 : complete + 1;
  if (torn_tail_bytes) *torn_tail_bytes = static_cast<long>(text.size() - complete);
  rows->clear();
  std::map<std::string, int> line_of_key;
  std::size_t pos = 0;
  int line_no = 0;
  while (pos < complete) {
    const std::size_t nl = text.find('\n', pos);
    const std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    if (line_no == 1) {
      // The current header (possibly followed by later columns), or the first or second schema's.
      std::string first, second;
      for (std::size_t i = 0; i < kFirstSchemaColumns; ++i) first += (i ? "," : "") + TrialCsvColumns()[i];
      for (std::size_t i = 0; i < kSecondSchemaColumns; ++i) second += (i ? "," : "") + TrialCsvColumns()[i];
      const std::string current = TrialCsvHeader().substr(0, TrialCsvHeader().size() - 1);
      if (!line.empty() && line.back() == '\r') {
        *error = Diagnostic{SourceMark{path, 1, 1}, "", "the file has CR LF (Windows) line ends; trials.csv lines end in LF alone "
                                                      "(convert it, e.g. sed -i 's/\\r$//' trials.csv)"};
        return false;
      }
      if (line != first && line != second && line.rfind(current, 0) != 0) {
        *error = Diagnostic{SourceMark{path, 1, 1}, "", "not a trials.csv header (expected the columns of results/SCHEMA.md)"};
        return false;
      }
      continue;
    }
    if (line.empty()) continue;
    TrialRecord r;
    std::string e;
    if (!ParseTrialRow(line, &r, &e)) {
      *error = Diagnostic{SourceMark{path, line_no, 1}, "", e};
      return false;
    }
    // The key is unique in every reader: a row appended twice would count twice in a table
    // and make a resume skip a trial it never ran.
    const auto [at, inserted] = line_of_key.emplace(TrialKeyString(r.method, r.obstacles, r.trial, r.cell), line_no);
    if (!inserted) {
      *error = Diagnostic{SourceMark{path, line_no, 1}, "",
                          "trial " + at->first + " is also at line " + std::to_string(at->second) +
                              " (a duplicate key: (cell, method, obstacles, trial) must be unique)"};
      return false;
    }
    rows->push_back(std::move(r));
  }
  return true;
}

void SortCanonical(std::vector<TrialRecord>* rows) {
  std::stable_sort(rows->begin(), rows->end(), [](const TrialRecord& a, const TrialRecord& b) {
    return std::tie(a.cell, a.method, a.obstacles, a.trial) < std::tie(b.cell, b.method, b.obstacles, b.trial);
  });
}

std::string DeterministicRow(const TrialRecord& r) {
  TrialRecord d = r;
  d.plan_ms_median = d.plan_ms_max = d.wall_s = 0.0;
  return FormatTrialRow(d);
}

bool WriteTrialsCsvAtomic(const std::string& path, const std::vector<TrialRecord>& rows,
                          std::string* error) {
  std::string text = TrialCsvHeader();
  for (const TrialRecord& r : rows) text += FormatTrialRow(r);
  return WriteFileAtomic(path, text, error);
}

std::string TrialKeyString(const std::string& method, int obstacles, int trial, const std::string& cell) {
  const std::string key = method + "/" + std::to_string(obstacles) + "/" + std::to_string(trial);
  return cell.empty() ? key : cell + "/" + key;
}

}  // namespace spot::campaign
