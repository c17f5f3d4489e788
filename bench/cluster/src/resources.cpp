// Resource flags. Strict on purpose: the values go verbatim into #SBATCH lines, and a typo must
// fail here with the flag's name, not minutes later in a queue with sbatch's wording.
#include "spot/cluster/resources.hpp"

#include <algorithm>
#include <cctype>

namespace spot::cluster {

namespace {

bool AllDigits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

// Parses a bounded non-negative integer; false when not digits or above max.
bool ParseBounded(const std::string& s, long long max, long long* v) {
  if (!AllDigits(s) || s.size() > 12) return false;
  *v = std::stoll(s);
  return *v <= max;
}

std::string Error(const std::string& flag, const std::string& text, const std::string& what) {
  return "spotsim: error: " + flag + " '" + text + "': " + what;
}

std::string ParseRange(const std::string& flag, const std::string& text, long long lo, long long hi, int* out) {
  long long v = 0;
  if (!ParseBounded(text, hi, &v) || v < lo) {
    return Error(flag, text, "expected an integer from " + std::to_string(lo) + " to " + std::to_string(hi));
  }
  *out = static_cast<int>(v);
  return "";
}

}  // namespace

std::string ParseShardCount(const std::string& text, int* shards) {
  return ParseRange("--shards", text, 1, 100000, shards);
}

std::string ParseCpusPerTask(const std::string& text, int* cpus) {
  return ParseRange("--cpus-per-task", text, 1, 1024, cpus);
}

std::string ParseConcurrent(const std::string& text, int* concurrent) {
  return ParseRange("--concurrent", text, 1, 4096, concurrent);
}

std::string ParseWallTime(const std::string& text, long long* seconds) {
  const std::string usage = "expected HH:MM:SS or D-HH:MM:SS (e.g. 02:00:00 or 1-12:00:00)";
  std::string rest = text;
  long long days = 0;
  const std::size_t dash = rest.find('-');
  if (dash != std::string::npos) {
    if (!ParseBounded(rest.substr(0, dash), 365, &days)) return Error("--time", text, usage);
    rest = rest.substr(dash + 1);
  }
  // Exactly three fields HH:MM:SS.
  long long f[3] = {0, 0, 0};
  std::size_t start = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t colon = i < 2 ? rest.find(':', start) : rest.size();
    if (colon == std::string::npos) return Error("--time", text, usage);
    const std::string part = rest.substr(start, colon - start);
    if (part.size() > 4 || !ParseBounded(part, 9999, &f[i])) return Error("--time", text, usage);
    start = colon + 1;
  }
  if (rest.find(':', rest.rfind(':') + 1) != std::string::npos) return Error("--time", text, usage);
  if (f[1] >= 60 || f[2] >= 60) return Error("--time", text, "minutes and seconds must be below 60; " + usage);
  if (dash != std::string::npos && f[0] >= 24) return Error("--time", text, "hours must be below 24 after D-; " + usage);
  const long long total = ((days * 24 + f[0]) * 60 + f[1]) * 60 + f[2];
  if (total <= 0) return Error("--time", text, "the limit must be at least one second");
  *seconds = total;
  return "";
}

std::string ParseMemory(const std::string& text, long long* megabytes) {
  const std::string usage = "expected a positive amount with an optional unit K, M, G or T (e.g. 500M, 4G)";
  if (text.empty()) return Error("--mem", text, usage);
  std::string digits = text;
  long long per_unit_kib = 1024;  // M
  const char last = static_cast<char>(std::toupper(static_cast<unsigned char>(text.back())));
  if (!std::isdigit(static_cast<unsigned char>(text.back()))) {
    digits = text.substr(0, text.size() - 1);
    switch (last) {
      case 'K': per_unit_kib = 1; break;
      case 'M': per_unit_kib = 1024; break;
      case 'G': per_unit_kib = 1024LL * 1024; break;
      case 'T': per_unit_kib = 1024LL * 1024 * 1024; break;
      default: return Error("--mem", text, usage);
    }
  }
  long long v = 0;
  if (!ParseBounded(digits, 1LL << 40, &v) || v < 1) return Error("--mem", text, usage);
  const long long kib = v * per_unit_kib;
  if (kib / per_unit_kib != v || kib > (1LL << 50)) return Error("--mem", text, "amount too large");
  *megabytes = (kib + 1023) / 1024;
  return "";
}

std::string CheckPartition(const std::string& text) {
  const bool ok = !text.empty() && text.size() <= 128 && text[0] != '-' &&
                  std::all_of(text.begin(), text.end(), [](unsigned char c) {
                    return std::isalnum(c) != 0 || c == '_' || c == '-' || c == '.';
                  });
  return ok ? "" : Error("--partition", text, "expected a partition name (letters, digits, '_', '-', '.')");
}

}  // namespace spot::cluster
