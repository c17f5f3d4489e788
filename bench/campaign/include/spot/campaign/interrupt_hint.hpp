// What an interrupted `spotsim run` says on its way out: SIGINT or SIGTERM print
//   spotsim: interrupted: N of M trials done; continue with: <command> --resume
// on stderr (N: rows in trials.csv, M: trials of this shard), then the signal takes its default
// action (the trial children die with the runner: PR_SET_PDEATHSIG).
#pragma once

#include <string>
#include <vector>

namespace spot::campaign {

// The command line that continues a run: argv shell-quoted, with `--resume` appended unless it is
// there already.
std::string ResumeCommand(const std::vector<std::string>& argv);

// Installs the handlers for its lifetime (the previous ones are restored after). One at a time.
class InterruptHint {
 public:
  InterruptHint(int total, int done, const std::string& command);
  ~InterruptHint();
  InterruptHint(const InterruptHint&) = delete;
  InterruptHint& operator=(const InterruptHint&) = delete;
};

// One more trial recorded (async-signal-safe counter the handler prints).
void InterruptHintTrialDone();

}  // namespace spot::campaign
