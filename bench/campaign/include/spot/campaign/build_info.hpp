// The git revision this binary was built from, baked in at build time (cmake/WriteBuildInfo.cmake
// runs at every build and rewrites the generated source only when HEAD or the dirty state change).
#pragma once

#include <string>

namespace spot::campaign {

// `git rev-parse HEAD` of the source tree when the binary was built, or "unknown".
const char* BuildGitRevision();
// True when tracked files differed from HEAD at build time.
bool BuildGitDirty();
// BuildGitRevision() plus "-dirty" when BuildGitDirty().
inline std::string BuildRevisionString() {
  return std::string(BuildGitRevision()) + (BuildGitDirty() ? "-dirty" : "");
}

}  // namespace spot::campaign
