// peak-rss OUT PROGRAM [ARGS...]: runs PROGRAM with its output to /dev/null and writes its peak
// resident memory in KiB (the kernel's account, wait4: it and its children) to the file OUT;
// exits with PROGRAM's exit code (127 when it cannot start).
//
// Why a program of its own: Linux keeps a process's peak resident memory across execve, and a
// child spawned by a benchmark starts as a view of the benchmark's memory (posix_spawn and fork
// alike), so wait4 reports at least what the benchmark held then. Spawned from this small
// process, PROGRAM's peak is its own.
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <cstdio>

extern char** environ;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: peak-rss OUT PROGRAM [ARGS...]\n");
    return 2;
  }
  posix_spawn_file_actions_t quiet;
  posix_spawn_file_actions_init(&quiet);
  posix_spawn_file_actions_addopen(&quiet, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&quiet, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, argv[2], &quiet, nullptr, argv + 2, environ);
  posix_spawn_file_actions_destroy(&quiet);
  if (spawned != 0) return 127;
  int status = 0;
  rusage usage{};
  if (wait4(pid, &status, 0, &usage) != pid) return 127;
  std::FILE* out = std::fopen(argv[1], "w");
  if (!out) return 127;
  std::fprintf(out, "%ld\n", usage.ru_maxrss);
  if (std::fclose(out) != 0) return 127;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}
