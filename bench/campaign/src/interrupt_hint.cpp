// The handler only calls async-signal-safe functions: the message is formatted before, the count
// is a lock-free atomic, the digits are written by hand.
#include "spot/campaign/interrupt_hint.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstring>

namespace spot::campaign {

namespace {

std::atomic<int> g_done{0};
char g_tail[8192];  // " of M trials done; continue with: <command>\n"
std::size_t g_tail_len = 0;
struct sigaction g_old_int, g_old_term;
pid_t g_pid = 0;  // the runner (a forked trial child inherits the handler but says nothing)

void WriteAll(const char* s, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(2, s, n);
    if (w <= 0) return;
    s += w;
    n -= static_cast<std::size_t>(w);
  }
}

void OnSignal(int sig) {
  if (::getpid() != g_pid) {
    ::signal(sig, SIG_DFL);
    ::raise(sig);
    return;
  }
  char digits[16];
  int n = g_done.load(), k = 0;
  do {
    digits[k++] = static_cast<char>('0' + n % 10);
    n /= 10;
  } while (n > 0 && k < 15);
  char head[40] = "\nspotsim: interrupted: ";
  std::size_t len = std::strlen(head);
  while (k > 0) head[len++] = digits[--k];
  WriteAll(head, len);
  WriteAll(g_tail, g_tail_len);
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

bool SafeShellWord(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || std::strchr("-_./=:,+@%", c))) return false;
  return true;
}

}  // namespace

std::string ResumeCommand(const std::vector<std::string>& argv) {
  std::string cmd;
  bool has_resume = false;
  for (const std::string& a : argv) {
    has_resume = has_resume || a == "--resume";
    std::string w = a;
    if (!SafeShellWord(a)) {
      w = "'";
      for (char c : a) w += c == '\'' ? std::string("'\\''") : std::string(1, c);
      w += "'";
    }
    cmd += (cmd.empty() ? "" : " ") + w;
  }
  if (cmd.empty()) cmd = "spotsim run ...";
  return has_resume ? cmd : cmd + " --resume";
}

InterruptHint::InterruptHint(int total, int done, const std::string& command) {
  g_pid = ::getpid();
  g_done.store(done);
  const std::string tail = " of " + std::to_string(total) + " trials done; continue with: " + command + "\n";
  g_tail_len = std::min(tail.size(), sizeof g_tail);
  std::memcpy(g_tail, tail.data(), g_tail_len);
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, &g_old_int);
  ::sigaction(SIGTERM, &sa, &g_old_term);
}

InterruptHint::~InterruptHint() {
  ::sigaction(SIGINT, &g_old_int, nullptr);
  ::sigaction(SIGTERM, &g_old_term, nullptr);
}

void InterruptHintTrialDone() { g_done.fetch_add(1); }

}  // namespace spot::campaign
