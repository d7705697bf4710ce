#pragma once

// Whole-process benchmarks: a program run as a fresh process, its output discarded, its peak
// resident memory from the kernel's account (wait4: the largest of it and its children), taken
// by the small peak-rss program (probes/peak_rss.cpp) that spawns it: spawned from the
// benchmark itself, its peak would count the benchmark's own memory (Linux keeps the peak
// across execve).

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

extern char** environ;

namespace rangemap::bench {

/// Runs `program` with these arguments, output to /dev/null; returns its peak resident memory in
/// MiB, or a negative number when it failed.
inline double runQuietly(const std::string& program, std::vector<std::string> args) {
  char report[] = "/tmp/rangemap-peak-rss-XXXXXX";
  const int fd = mkstemp(report);
  if (fd < 0) return -1;
  close(fd);
  args.insert(args.begin(), {PEAK_RSS, report, program});
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  int status = 0;
  const bool ran = posix_spawn(&pid, PEAK_RSS, nullptr, nullptr, argv.data(), environ) == 0 &&
                   waitpid(pid, &status, 0) == pid && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  long kib = -1;
  std::ifstream(report) >> kib;
  unlink(report);
  return ran && kib >= 0 ? double(kib) / 1024.0 : -1;
}

}  // namespace rangemap::bench
