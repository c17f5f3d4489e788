// One writer per output folder (results/SCHEMA.md "The output lock"): every command that writes
// a result folder (run, run --resume, merge, report, submit's local scheduler; export when it
// comes: one OutputLock::Acquire call) holds an exclusive flock(2) on DIR/.spotsim.lock for as
// long as it writes. A second writer does not wait: it exits 2 naming the holder's pid.
#pragma once

#include <string>
#include <vector>

namespace spot::campaign {

// The lock file's name inside the folder it guards.
inline constexpr const char* kOutputLockName = ".spotsim.lock";

// Whether `dir` can be an output folder: it is a folder (or can be created: its nearest existing
// ancestor is a folder) and it is writable. False with a message naming the problem (a file, a
// path below a file, /dev/null, no write permission): bad input, exit 2.
bool CheckOutputFolder(const std::string& dir, std::string* error);

class OutputLock {
 public:
  enum class Status { kHeld, kBusy, kError };

  OutputLock() = default;
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;
  ~OutputLock() { Release(); }

  // Create `dir` (mkdir -p) when missing, then take the lock without waiting. kHeld: this
  // process is the folder's only writer; stale temporaries of killed writers (`*.tmp` and
  // `*.tmp.<pid>.<n>` files in the folder) are removed. kBusy: another process holds it, *error
  // names its pid (exit 2). kError: the folder or the lock file cannot be made (*error; exit 2,
  // CheckOutputFolder's cases).
  // `lock_name`: another file name (submit keeps DIR/slurm/submit.lock).
  Status Acquire(const std::string& dir, std::string* error, const char* lock_name = kOutputLockName);

  // Unlock and delete the lock file; when `remove_created` the folders Acquire created are
  // removed again if they are empty (a run refused after the lock leaves nothing behind).
  void Release(bool remove_created = false);

  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
  std::string path_;
  std::vector<std::string> created_;  // folders made by Acquire, deepest last
};

// Atomic replacement of a whole folder (report; export when it comes): the new content is built
// in a temporary sibling (same parent, so relative links inside stay right), then swapped in with
// one renameat2(RENAME_EXCHANGE), so that a kill at any moment leaves the old folder or the whole
// new one. `lock` must hold `dir`; the sibling gets a hard link of the held lock file, so the
// folder stays locked across the swap.
class FolderReplacement {
 public:
  // Removes stale siblings of earlier, killed replacements (DIR.tmp.<pid>.<n>), then makes a new
  // one. False with *error.
  bool Begin(const std::string& dir, std::string* error);
  // The folder to write into.
  const std::string& temp_dir() const { return temp_; }
  // Swap it in and delete the old content. False with *error (the old folder is then intact).
  bool Commit(std::string* error);
  // Delete the temporary (a failed write): the old folder stays as it was.
  void Abandon();
  ~FolderReplacement() { Abandon(); }

 private:
  std::string dir_, temp_;
};

// A name for a temporary next to `path`, unique to this process and call: PATH.tmp.<pid>.<n>.
std::string UniqueTempPath(const std::string& path);

// Remove `*.tmp` and `*.tmp.<pid>.<n>` entries directly in `dir` (files, or folders when
// `folders`), left by killed writers. Call only while holding the folder's lock.
void RemoveStaleTemporaries(const std::string& dir, bool folders = false);

}  // namespace spot::campaign
