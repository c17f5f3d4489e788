// Why flock and not O_EXCL: a lock taken with flock(2) is released by the kernel when its holder
// dies (SIGKILL included), so a killed writer never leaves a folder locked; the pid in the file
// is only for the message. Why the inode check after locking: the file is deleted on release,
// and a process that opened it just before would otherwise hold a lock on a deleted file while a
// third one creates and locks a new one.
#include "spot/campaign/output_lock.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <cctype>
#include <cerrno>
#include <cstdio>  // renameat2 (glibc >= 2.28)
#include <cstring>

namespace spot::campaign {

namespace {

std::string Parent(const std::string& path) {
  std::string p = path;
  while (p.size() > 1 && p.back() == '/') p.pop_back();
  const std::size_t slash = p.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : p.substr(0, slash);
}

// "PATH.tmp" or "PATH.tmp.<digits>.<digits>".
bool IsTemporaryName(const std::string& n) {
  const std::size_t at = n.find(".tmp");
  if (at == std::string::npos || at == 0) return false;
  const std::string rest = n.substr(at + 4);
  if (rest.empty()) return true;
  if (rest[0] != '.') return false;
  const std::size_t dot = rest.find('.', 1);
  if (dot == std::string::npos || dot == 1 || dot + 1 == rest.size()) return false;
  for (std::size_t i = 1; i < rest.size(); ++i)
    if (i != dot && !std::isdigit(static_cast<unsigned char>(rest[i]))) return false;
  return true;
}

// The file or the folder with everything in it (links are removed, not followed).
void RemoveTree(const std::string& path) {
  std::error_code ec;
  std::filesystem::remove_all(path, ec);
}

std::string ReadPid(const std::string& path) {
  char buf[32] = {0};
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return "";
  const ssize_t n = ::read(fd, buf, sizeof buf - 1);
  ::close(fd);
  std::string s(buf, n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!s.empty() && !std::isdigit(static_cast<unsigned char>(s.back()))) s.pop_back();
  return s;
}

}  // namespace

bool CheckOutputFolder(const std::string& dir, std::string* error) {
  if (dir.empty()) {
    *error = "an output folder is required";
    return false;
  }
  struct stat st;
  if (::stat(dir.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode)) {
      *error = dir + " is not a folder (" + (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "a device" : "a file") + ")";
      return false;
    }
    if (::access(dir.c_str(), W_OK | X_OK) != 0) {
      *error = dir + ": cannot write into it (" + std::strerror(errno) + ")";
      return false;
    }
    return true;
  }
  if (errno == ENOTDIR) {
    *error = dir + ": a part of the path is a file, not a folder";
    return false;
  }
  // Missing: the nearest existing ancestor must be a writable folder.
  std::string up = Parent(dir);
  while (::stat(up.c_str(), &st) != 0) {
    if (errno == ENOTDIR) {
      *error = dir + ": a part of the path is a file, not a folder";
      return false;
    }
    if (up == "/" || up == ".") break;
    up = Parent(up);
  }
  if (!S_ISDIR(st.st_mode)) {
    *error = dir + ": " + up + " is a file, not a folder";
    return false;
  }
  if (::access(up.c_str(), W_OK | X_OK) != 0) {
    *error = dir + ": cannot create it in " + up + " (" + std::strerror(errno) + ")";
    return false;
  }
  return true;
}

OutputLock::Status OutputLock::Acquire(const std::string& dir, std::string* error, const char* lock_name) {
  Release();
  if (!CheckOutputFolder(dir, error)) return Status::kError;
  // mkdir -p, remembering what was made.
  std::vector<std::string> missing;
  for (std::string p = dir; !p.empty() && p != "/" && p != ".";) {
    struct stat st;
    if (::stat(p.c_str(), &st) == 0) break;
    missing.push_back(p);
    p = Parent(p);
  }
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
    if (::mkdir(it->c_str(), 0755) == 0) {
      created_.push_back(*it);
    } else if (errno != EEXIST) {
      *error = *it + ": cannot create the folder (" + std::strerror(errno) + ")";
      Release(true);
      return Status::kError;
    }
  }
  path_ = dir + "/" + lock_name;
  for (int attempt = 0; attempt < 16; ++attempt) {
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) {
      *error = path_ + ": cannot create the lock file (" + std::strerror(errno) + ")";
      Release(true);
      return Status::kError;
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd);
      const std::string pid = ReadPid(path_);
      *error = dir + " is being written by another spotsim" + (pid.empty() ? "" : " (pid " + pid + ")") +
               "; wait for it to finish or choose another --out";
      path_.clear();
      Release(true);
      return Status::kBusy;
    }
    struct stat by_fd, by_name;
    if (::fstat(fd, &by_fd) == 0 && ::stat(path_.c_str(), &by_name) == 0 && by_fd.st_ino == by_name.st_ino &&
        by_fd.st_dev == by_name.st_dev) {
      fd_ = fd;
      const std::string pid = std::to_string(::getpid()) + "\n";
      if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
        // The pid is only for another writer's message; the lock itself is held.
      }
      RemoveStaleTemporaries(dir);
      return Status::kHeld;
    }
    ::close(fd);  // the file was deleted by its last holder: lock the new one
  }
  *error = path_ + ": the lock file keeps being replaced";
  Release(true);
  return Status::kError;
}

void OutputLock::Release(bool remove_created) {
  if (fd_ >= 0) {
    ::unlink(path_.c_str());  // while still holding it (see the file comment)
    ::close(fd_);
    fd_ = -1;
  }
  path_.clear();
  if (remove_created)
    for (auto it = created_.rbegin(); it != created_.rend(); ++it) ::rmdir(it->c_str());  // fails when not empty
  created_.clear();
}

bool FolderReplacement::Begin(const std::string& dir, std::string* error) {
  dir_ = dir;
  while (dir_.size() > 1 && dir_.back() == '/') dir_.pop_back();
  const std::string parent = Parent(dir_);
  const std::string base = dir_.substr(dir_.rfind('/') == std::string::npos ? 0 : dir_.rfind('/') + 1);
  if (DIR* d = ::opendir(parent.c_str())) {
    std::vector<std::string> names;
    while (const dirent* e = ::readdir(d)) names.emplace_back(e->d_name);
    ::closedir(d);
    for (const std::string& n : names)
      if (n.rfind(base + ".tmp.", 0) == 0 && IsTemporaryName(n)) RemoveTree(parent + "/" + n);
  }
  temp_ = UniqueTempPath(dir_);
  if (::mkdir(temp_.c_str(), 0755) != 0) {
    *error = temp_ + ": " + std::strerror(errno);
    temp_.clear();
    return false;
  }
  const std::string lock = dir_ + "/" + kOutputLockName;
  if (::link(lock.c_str(), (temp_ + "/" + kOutputLockName).c_str()) != 0) {
    *error = temp_ + ": cannot carry the lock over: " + std::strerror(errno);
    Abandon();
    return false;
  }
  return true;
}

bool FolderReplacement::Commit(std::string* error) {
  if (::renameat2(AT_FDCWD, temp_.c_str(), AT_FDCWD, dir_.c_str(), RENAME_EXCHANGE) != 0) {
    *error = dir_ + ": cannot swap the new content in: " + std::strerror(errno);
    return false;
  }
  Abandon();  // temp_ now names the old content
  return true;
}

void FolderReplacement::Abandon() {
  if (!temp_.empty()) RemoveTree(temp_);
  temp_.clear();
}

std::string UniqueTempPath(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  return path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
}

void RemoveStaleTemporaries(const std::string& dir, bool folders) {
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  std::vector<std::string> names;
  while (const dirent* e = ::readdir(d)) names.emplace_back(e->d_name);
  ::closedir(d);
  for (const std::string& n : names) {
    if (!IsTemporaryName(n)) continue;
    const std::string p = dir + "/" + n;
    struct stat st;
    if (::lstat(p.c_str(), &st) != 0) continue;
    if (S_ISDIR(st.st_mode)) {
      if (folders) RemoveTree(p);
    } else {
      ::unlink(p.c_str());
    }
  }
}

}  // namespace spot::campaign
