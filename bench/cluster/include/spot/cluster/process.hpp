// Child processes for the cluster commands: run a client (sbatch, squeue, scancel) and capture
// its output, and start a shard as a local process. argv is executed directly (no shell).
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace spot::cluster {

// What a finished command produced.
struct CommandResult {
  // Exit status (0..255), 128 + signal when killed, 127 when it could not be executed.
  int status = 127;
  std::string out;  // stdout
  std::string err;  // stderr
};

// Run argv[0] (looked up in PATH) with `stdin_text` on its stdin; wait for it.
CommandResult RunCommand(const std::vector<std::string>& argv, const std::string& stdin_text = "");

// True when `name` is an executable found in PATH.
bool InPath(const std::string& name);

// Start argv with stdout and stderr appended to the given files. The child gets SIGKILL when this
// process dies (a killed `submit --scheduler local` leaves no shard running). -1 on failure.
pid_t SpawnLogged(const std::vector<std::string>& argv, const std::string& out_path, const std::string& err_path);

// Wait for any child; *status as in CommandResult. -1 when there is none.
pid_t WaitAny(int* status);

// The absolute path of the running binary (/proc/self/exe).
std::string SelfExecutable();

}  // namespace spot::cluster
