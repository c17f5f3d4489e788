// A planner's process: started with its standard input and output connected to us, one line per
// message (docs/process-protocol.md). The process gets its own process group, is killed when the
// trial process dies (PR_SET_PDEATHSIG), and Stop() kills the whole group, so nothing it started
// outlives the trial. Standard error goes to a file, capped. Every wait has a deadline; nothing here
// raises SIGPIPE (stdin and stdout are socket pairs written with MSG_NOSIGNAL).
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <string>
#include <vector>

namespace spot::process {

// How to start the process.
struct ChildOptions {
  // Program and arguments; argv[0] is looked up in PATH when it has no '/'.
  std::vector<std::string> argv;
  // Working directory of the process (empty: ours).
  std::string working_dir;
  // Standard error is appended to this file (empty: discarded).
  std::string stderr_path;
  // At most this many bytes of standard error are kept; the rest is counted and dropped [bytes].
  std::size_t stderr_cap_bytes = std::size_t{1} << 20;
};

// What ReadLine found.
enum class ReadStatus {
  kLine,     // a whole line (without its '\n')
  kTimeout,  // no whole line before the deadline
  kClosed,   // the process closed its output (or exited) before a whole line
  kTooLong,  // the line grew beyond the limit
};
const char* to_string(ReadStatus s);

// One child process. Not copyable; the destructor stops it.
class ChildProcess {
 public:
  ChildProcess() = default;
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // Start the process; false with *error when it cannot be started (not found, not executable,
  // exec failed: the errno of the child's exec is reported).
  bool Start(const ChildOptions& options, std::string* error);
  // Send `line` plus '\n' within timeout_s [s] (standard error is drained meanwhile); false with
  // *error when the process closed its input or the deadline passed.
  bool WriteLine(const std::string& line, double timeout_s, std::string* error);
  // Wait up to timeout_s [s] for one line of at most max_bytes.
  ReadStatus ReadLine(double timeout_s, std::size_t max_bytes, std::string* line);
  // Close the process's input, give it grace_s [s] to exit, then SIGKILL its process group; reap.
  void Stop(double grace_s);
  // True while started and not stopped.
  bool running() const { return pid_ > 0; }
  // Process id (= its process group id), -1 when not running.
  pid_t pid() const { return pid_; }
  // How the process ended, as a sentence ("exited with status 3", "killed by signal 9"); empty
  // while it runs or when unknown.
  std::string exit_description();
  // Bytes of standard error received, and how many of them were dropped beyond the cap.
  std::size_t stderr_bytes() const { return stderr_bytes_; }
  std::size_t stderr_dropped_bytes() const { return stderr_dropped_; }

 private:
  // Read what standard error has (non-blocking) into the log.
  void DrainStderr();
  void CloseFds();

  pid_t pid_ = -1;
  int in_fd_ = -1;   // we write the child's stdin
  int out_fd_ = -1;  // we read the child's stdout
  int err_fd_ = -1;  // we read the child's stderr
  int log_fd_ = -1;  // standard error log
  std::size_t stderr_cap_ = 0;
  std::size_t stderr_bytes_ = 0;
  std::size_t stderr_dropped_ = 0;
  std::string buffer_;  // stdout bytes after the last line returned
  bool out_closed_ = false;
  int wait_status_ = -1;  // waitpid status once reaped
};

// Resolve a command's program as execvp would (PATH when it has no '/', else relative to
// base_dir): the absolute path, or empty with *error ("not found", "not executable").
std::string ResolveProgram(const std::string& program, const std::string& base_dir, std::string* error);

}  // namespace spot::process
