// Why sockets for stdin/stdout: a write to a pipe whose reader has gone raises SIGPIPE in the whole
// trial process; send(MSG_NOSIGNAL) on a socket returns EPIPE instead. Standard error stays a pipe
// (we only read it). Exec failures come back through a close-on-exec pipe carrying the errno.
#include "spot/process/child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <string>
#include <string_view>

namespace spot::process {

namespace {

using Clock = std::chrono::steady_clock;

Clock::time_point Deadline(double timeout_s) {
  if (!(timeout_s > 0.0)) timeout_s = 0.0;
  if (timeout_s > 1e6) timeout_s = 1e6;
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
}

// Milliseconds left until the deadline (0 when past), for poll().
int MillisLeft(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
  if (left <= 0) return 0;
  return left > 1000000 ? 1000000 : static_cast<int>(left);
}

void SetNonBlocking(int fd) { ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK); }

void CloseFd(int* fd) {
  if (*fd >= 0) ::close(*fd);
  *fd = -1;
}

bool IsExecutableFile(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

}  // namespace

const char* to_string(ReadStatus s) {
  switch (s) {
    case ReadStatus::kLine: return "line";
    case ReadStatus::kTimeout: return "timeout";
    case ReadStatus::kClosed: return "closed";
    case ReadStatus::kTooLong: return "too long";
  }
  return "?";
}

std::string ResolveProgram(const std::string& program, const std::string& base_dir, std::string* error) {
  if (program.empty()) {
    *error = "empty command";
    return "";
  }
  if (program.find('/') != std::string::npos) {
    std::string path = program;
    if (program[0] != '/' && !base_dir.empty()) path = base_dir + "/" + program;
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) {
      *error = "'" + path + "' not found";
      return "";
    }
    if (!IsExecutableFile(path)) {
      *error = "'" + path + "' is not an executable file";
      return "";
    }
    return path;
  }
  const char* env = std::getenv("PATH");
  const std::string dirs = env != nullptr ? env : "/usr/local/bin:/usr/bin:/bin";
  std::size_t begin = 0;
  while (begin <= dirs.size()) {
    std::size_t end = dirs.find(':', begin);
    if (end == std::string::npos) end = dirs.size();
    const std::string dir = end > begin ? dirs.substr(begin, end - begin) : ".";
    const std::string path = dir + "/" + program;
    if (IsExecutableFile(path)) return path;
    begin = end + 1;
  }
  *error = "'" + program + "' not found in PATH";
  return "";
}

ChildProcess::~ChildProcess() { Stop(0.0); }

bool ChildProcess::Start(const ChildOptions& options, std::string* error) {
  Stop(0.0);
  if (options.argv.empty()) {
    *error = "empty command";
    return false;
  }
  int in_pair[2] = {-1, -1};
  int out_pair[2] = {-1, -1};
  int err_pipe[2] = {-1, -1};
  int exec_pipe[2] = {-1, -1};
  auto close_all = [&] {
    for (int* p : {in_pair, out_pair, err_pipe, exec_pipe}) {
      CloseFd(&p[0]);
      CloseFd(&p[1]);
    }
  };
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, in_pair) != 0 ||
      ::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, out_pair) != 0 || ::pipe2(err_pipe, O_CLOEXEC) != 0 ||
      ::pipe2(exec_pipe, O_CLOEXEC) != 0) {
    *error = std::string("cannot create pipes: ") + std::strerror(errno);
    close_all();
    return false;
  }
  if (!options.stderr_path.empty()) {
    log_fd_ = ::open(options.stderr_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (log_fd_ < 0) {
      *error = "cannot open " + options.stderr_path + ": " + std::strerror(errno);
      close_all();
      return false;
    }
  }
  std::vector<char*> argv;
  argv.reserve(options.argv.size() + 1);
  for (const std::string& a : options.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    *error = std::string("fork: ") + std::strerror(errno);
    close_all();
    CloseFd(&log_fd_);
    return false;
  }
  if (pid == 0) {
    // Child: only async-signal-safe calls until exec.
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);  // the trial process died before the prctl
    ::signal(SIGPIPE, SIG_DFL);
    ::dup2(in_pair[1], 0);
    ::dup2(out_pair[1], 1);
    ::dup2(err_pipe[1], 2);
    if (!options.working_dir.empty() && ::chdir(options.working_dir.c_str()) != 0) {
      const int e = errno;
      (void)!::write(exec_pipe[1], &e, sizeof e);
      ::_exit(127);
    }
    ::execvp(argv[0], argv.data());
    const int e = errno;
    (void)!::write(exec_pipe[1], &e, sizeof e);
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // both sides set it: no race with a kill of the group
  CloseFd(&in_pair[1]);
  CloseFd(&out_pair[1]);
  CloseFd(&err_pipe[1]);
  CloseFd(&exec_pipe[1]);
  int child_errno = 0;
  ssize_t n;
  do {
    n = ::read(exec_pipe[0], &child_errno, sizeof child_errno);
  } while (n < 0 && errno == EINTR);
  CloseFd(&exec_pipe[0]);
  pid_ = pid;
  in_fd_ = in_pair[0];
  out_fd_ = out_pair[0];
  err_fd_ = err_pipe[0];
  SetNonBlocking(in_fd_);
  SetNonBlocking(out_fd_);
  SetNonBlocking(err_fd_);
  stderr_cap_ = options.stderr_cap_bytes;
  stderr_bytes_ = stderr_dropped_ = 0;
  buffer_.clear();
  out_closed_ = false;
  wait_status_ = -1;
  if (n == static_cast<ssize_t>(sizeof child_errno)) {
    *error = "cannot execute '" + options.argv[0] + "': " + std::strerror(child_errno);
    Stop(0.0);
    return false;
  }
  return true;
}

void ChildProcess::DrainStderr() {
  if (err_fd_ < 0) return;
  char chunk[65536];
  for (;;) {
    const ssize_t n = ::read(err_fd_, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) CloseFd(&err_fd_);
      return;
    }
    const auto got = static_cast<std::size_t>(n);
    const std::size_t room = stderr_bytes_ - stderr_dropped_ < stderr_cap_ ? stderr_cap_ - (stderr_bytes_ - stderr_dropped_) : 0;
    const std::size_t keep = got < room ? got : room;
    if (keep > 0 && log_fd_ >= 0) (void)!::write(log_fd_, chunk, keep);
    stderr_bytes_ += got;
    stderr_dropped_ += got - keep;
  }
}

bool ChildProcess::WriteLine(const std::string& line, double timeout_s, std::string* error) {
  if (in_fd_ < 0) {
    *error = "the planner's input is closed";
    return false;
  }
  const auto deadline = Deadline(timeout_s);
  // The line, then its '\n' (no copy of a request that may carry a whole cloud).
  for (const std::string_view data : {std::string_view(line), std::string_view("\n")}) {
    std::size_t sent = 0;
    while (sent < data.size()) {
      const ssize_t n = ::send(in_fd_, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
      if (n > 0) {
        sent += static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
        *error = std::string("the planner closed its input (") + std::strerror(errno) + ")";
        return false;
      }
      pollfd fds[2] = {{in_fd_, POLLOUT, 0}, {err_fd_, POLLIN, 0}};
      const int left = MillisLeft(deadline);
      if (left == 0) {
        *error = "the planner did not read its input within the timeout";
        return false;
      }
      if (::poll(fds, err_fd_ >= 0 ? 2 : 1, left) < 0 && errno != EINTR) {
        *error = std::string("poll: ") + std::strerror(errno);
        return false;
      }
      if (err_fd_ >= 0 && (fds[1].revents & (POLLIN | POLLHUP)) != 0) DrainStderr();
    }
  }
  return true;
}

ReadStatus ChildProcess::ReadLine(double timeout_s, std::size_t max_bytes, std::string* line) {
  const auto deadline = Deadline(timeout_s);
  std::size_t scanned = 0;
  for (;;) {
    const std::size_t nl = buffer_.find('\n', scanned);
    if (nl != std::string::npos) {
      if (nl > max_bytes) return ReadStatus::kTooLong;
      line->assign(buffer_, 0, nl);
      buffer_.erase(0, nl + 1);
      return ReadStatus::kLine;
    }
    if (buffer_.size() > max_bytes) return ReadStatus::kTooLong;
    scanned = buffer_.size();
    if (out_closed_ || out_fd_ < 0) return ReadStatus::kClosed;
    pollfd fds[2] = {{out_fd_, POLLIN, 0}, {err_fd_, POLLIN, 0}};
    const int left = MillisLeft(deadline);
    const int ready = ::poll(fds, err_fd_ >= 0 ? 2 : 1, left);
    if (ready < 0 && errno != EINTR) return ReadStatus::kClosed;
    if (err_fd_ >= 0 && (fds[1].revents & (POLLIN | POLLHUP)) != 0) DrainStderr();
    if ((fds[0].revents & (POLLIN | POLLHUP | POLLERR)) != 0) {
      char chunk[65536];
      for (;;) {
        const ssize_t n = ::recv(out_fd_, chunk, sizeof chunk, 0);
        if (n > 0) {
          buffer_.append(chunk, static_cast<std::size_t>(n));
          if (buffer_.size() > max_bytes + 1 && buffer_.find('\n', scanned) == std::string::npos) break;
          continue;
        }
        if (n < 0 && errno == EINTR) continue;
        if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK)) out_closed_ = true;
        break;
      }
      continue;
    }
    if (left == 0) return ReadStatus::kTimeout;
  }
}

std::string ChildProcess::exit_description() {
  if (pid_ > 0 && wait_status_ < 0) {
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) wait_status_ = status;
  }
  if (wait_status_ < 0) return "";
  if (WIFEXITED(wait_status_)) return "exited with status " + std::to_string(WEXITSTATUS(wait_status_));
  if (WIFSIGNALED(wait_status_)) return "killed by signal " + std::to_string(WTERMSIG(wait_status_));
  return "";
}

void ChildProcess::CloseFds() {
  CloseFd(&in_fd_);
  CloseFd(&out_fd_);
  CloseFd(&err_fd_);
  CloseFd(&log_fd_);
}

void ChildProcess::Stop(double grace_s) {
  if (pid_ <= 0) {
    CloseFds();
    return;
  }
  CloseFd(&in_fd_);  // end of input: a well-behaved planner exits now
  const auto deadline = Deadline(grace_s);
  while (wait_status_ < 0) {
    DrainStderr();
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      wait_status_ = status;
      break;
    }
    if (r < 0 || MillisLeft(deadline) == 0) break;
    ::usleep(5000);
  }
  ::kill(-pid_, SIGKILL);  // the whole group: the planner and anything it started
  if (wait_status_ < 0) {
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    wait_status_ = status;
  }
  DrainStderr();
  CloseFds();
  pid_ = -1;
}

}  // namespace spot::process
