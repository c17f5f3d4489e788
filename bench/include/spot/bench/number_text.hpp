// Numbers as text, the same everywhere in bench/ (trials.csv, traces, meta.json's hand-off):
// std::to_chars / std::from_chars, so independent of the C locale (strtod and printf read and
// write "3,5" under a German LC_NUMERIC) and exact (the shortest form round-trips bit for bit).
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <system_error>

namespace spot::bench {

// The shortest text that reads back as exactly v ("0.1", "1e-300", "-0"); "nan", "inf", "-inf"
// for non-finite values (JSON writers write null instead: see loop/json_writer.hpp).
inline void AppendShortest(std::string* out, double v) {
  if (!std::isfinite(v)) {
    *out += std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
    return;
  }
  char buf[32];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);
  out->append(buf, r.ptr);
}
inline std::string ShortestText(double v) {
  std::string s;
  AppendShortest(&s, v);
  return s;
}

// printf's "%.{digits}g" without the locale: the trace writer's format (12 significant digits,
// sub-micrometre for positions). Non-finite: as AppendShortest.
inline void AppendGeneral(std::string* out, double v, int digits) {
  if (!std::isfinite(v)) {
    AppendShortest(out, v);
    return;
  }
  char buf[64];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, digits);
  out->append(buf, r.ptr);
}

// Fixed decimals; a value that rounds to zero prints without a sign ("-0.000000" -> "0.000000"),
// so that the text is a function of the rounded value. Non-finite: as AppendShortest.
inline std::string FixedText(double v, int decimals) {
  if (!std::isfinite(v)) return ShortestText(v);
  char buf[400];  // |v| <= 1.8e308: at most 309 integer digits, plus decimals
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  std::string s(buf, r.ec == std::errc() ? r.ptr : buf);
  if (!s.empty() && s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

// Whole-string parses: false on empty text, trailing characters, leading '+' or spaces, overflow.
// Doubles accept what to_chars writes plus "inf", "-inf" and "nan".
inline bool ParseDouble(std::string_view s, double* out) {
  if (s.empty()) return false;
  double v = 0;
  const std::from_chars_result r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return false;
  *out = v;
  return true;
}
inline bool ParseInt(std::string_view s, int* out) {
  if (s.empty()) return false;
  int v = 0;
  const std::from_chars_result r = std::from_chars(s.data(), s.data() + s.size(), v, 10);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return false;
  *out = v;
  return true;
}
inline bool ParseU64(std::string_view s, std::uint64_t* out) {
  if (s.empty()) return false;
  std::uint64_t v = 0;
  const std::from_chars_result r = std::from_chars(s.data(), s.data() + s.size(), v, 10);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return false;
  *out = v;
  return true;
}

}  // namespace spot::bench
