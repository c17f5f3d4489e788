#include "spot/diagnostic/diagnostic.hpp"

namespace spot {

const char* to_string(Severity s) {
  switch (s) {
    case Severity::kError: return "error";
    case Severity::kWarning: return "warning";
    case Severity::kNote: return "note";
  }
  return "error";
}

std::string FormatDiagnostic(const Diagnostic& d) {
  std::string s;
  if (d.mark.file.empty() || d.mark.line <= 0) {
    s = std::string("spotsim: ") + to_string(d.severity) + ": ";
    if (!d.mark.file.empty()) s += d.mark.file + ": ";
  } else {
    s = d.mark.file + ":" + std::to_string(d.mark.line) + ":" + std::to_string(d.mark.column > 0 ? d.mark.column : 1) +
        ": " + to_string(d.severity) + ": ";
  }
  if (!d.key_path.empty()) s += d.key_path + ": ";
  return s + d.message;
}

Diagnostic FlagDiagnostic(std::string key_path, std::string message) {
  return Diagnostic{SourceMark{}, std::move(key_path), std::move(message), Severity::kError};
}

}  // namespace spot
