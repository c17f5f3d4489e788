// One type for every problem reported to a user: a scenario file's validation (scenarios/), a
// command-line flag (bench/cli), a trace file (bench/trace), a trials.csv row, a method option.
// Libraries produce Diagnostics; the text `FILE:LINE:COL: severity: KEY.PATH: message` is made in
// one place, FormatDiagnostic, which the CLI prints (and which a trial's error row uses).
// Header plus one small source file with no dependency (target spot::diagnostic).
#pragma once

#include <string>
#include <vector>

namespace spot {

// Where a value came from (1-based; line 0 = not from a file, e.g. a command-line flag).
struct SourceMark {
  std::string file;
  int line = 0;
  int column = 0;
};

enum class Severity { kError, kWarning, kNote };
// "error", "warning", "note".
const char* to_string(Severity s);

struct Diagnostic {
  SourceMark mark;
  // Dotted key path (`obstacles.counts[1]`, `--obstacles`); empty when the message says it all.
  std::string key_path;
  std::string message;
  Severity severity = Severity::kError;
};

// `FILE:LINE:COL: error: KEY: MESSAGE` when the mark names a file with a line, `spotsim: error:
// FILE: KEY: MESSAGE` for a file as a whole (line 0: cannot open it) and `spotsim: error: KEY:
// MESSAGE` without a file (flags); the key part is left out when empty.
std::string FormatDiagnostic(const Diagnostic& d);

// A flag or other input without a position: `spotsim: error: KEY: MESSAGE`.
Diagnostic FlagDiagnostic(std::string key_path, std::string message);

}  // namespace spot
