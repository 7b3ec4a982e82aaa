// The command-line tools' tests run them through the shell: exit status, what they printed (stdout
// and stderr together) and how long they took.
#pragma once

#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace stride::test {

struct ShellResult {
  int rc = -1;      // exit status; -1 when it did not exit normally (or could not start)
  std::string out;  // stdout and stderr
  double wall_s = 0.0;
};

inline ShellResult run_shell(const std::string& cmd) {
  ShellResult r;
  const auto t0 = std::chrono::steady_clock::now();
  std::FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace stride::test
