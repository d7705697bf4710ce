#include "VdbReaderChild.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <exception>
#include <fstream>

// The child process of readVdb: OpenVDB's reader, fenced in.

// Sanitizers (and libFuzzer through them) report a death in a callback of their own; in the
// child a damaged file's report is not the process's to make. Weak: absent in plain builds.
extern "C" void __sanitizer_set_death_callback(void (*callback)()) __attribute__((weak));

namespace rangemap::io::detail {

void VdbVoxelWriter::record(VdbRecord kind, const void* data, std::size_t size) {
  buffer_.push_back(static_cast<char>(kind));
  const char* bytes = static_cast<const char*>(data);
  buffer_.insert(buffer_.end(), bytes, bytes + size);
  if (buffer_.size() >= (1 << 16)) flush();
}

void VdbVoxelWriter::error(const std::string& message) {
  const auto size = static_cast<std::uint32_t>(std::min<std::size_t>(message.size(), 1000));
  buffer_.push_back(static_cast<char>(VdbRecord::error));
  buffer_.insert(buffer_.end(), reinterpret_cast<const char*>(&size), reinterpret_cast<const char*>(&size) + sizeof size);
  buffer_.insert(buffer_.end(), message.begin(), message.begin() + size);
  flush();
}

void VdbVoxelWriter::flush() {
  std::size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) ::_exit(1);  // the parent is gone: nothing to tell
    done += std::size_t(n);
  }
  buffer_.clear();
}


namespace {

/// The CPU time the child may use: OpenVDB can loop for ever on a damaged file.
rlim_t childCpuSeconds(std::size_t file_bytes) { return 3 + rlim_t(file_bytes >> 21); }

}  // namespace

void runVdbReaderChild(const VdbModuleApi& vdb, const std::string& bytes, int fd, int parent) {
  // The child never outlives its parent, holds no descriptor but its pipe (a pipeline reading
  // the parent's output must see it end), and whatever OpenVDB does on a damaged file stays in
  // here: no output, a CPU-time limit, and fatal signals that end the child plainly (instead of
  // in a handler of the parent's, a fuzzer's or a sanitizer's).
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(1);
  if (const int null = ::open("/dev/null", O_WRONLY); null >= 0) {
    ::dup2(null, STDOUT_FILENO), ::dup2(null, STDERR_FILENO);
  }
  if (fd > 3) ::close_range(3, unsigned(fd - 1), 0);
  ::close_range(unsigned(fd + 1), ~0u, 0);
  for (int sig : {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGPIPE, SIGXCPU}) ::signal(sig, SIG_DFL);
  if (&__sanitizer_set_death_callback != nullptr) __sanitizer_set_death_callback(nullptr);
  const rlimit cpu{childCpuSeconds(bytes.size()), childCpuSeconds(bytes.size()) + 5};
  setrlimit(RLIMIT_CPU, &cpu);
  // Room for OpenVDB's own structures beyond what the process holds (sanitizer shadow included).
  rlim_t used = 0;
  if (std::ifstream statm("/proc/self/statm"); statm >> used) used *= rlim_t(sysconf(_SC_PAGESIZE));
  const rlim_t most = used + (rlim_t(2) << 30) + 64 * rlim_t(bytes.size());
  const rlimit address_space{most, most};
  setrlimit(RLIMIT_AS, &address_space);
  detail::VdbVoxelWriter out(fd);
  std::string error;
  if (!vdb.read(bytes, out, error)) {
    out.error(error);
    ::_exit(1);
  }
  out.end();
  ::_exit(0);
}

}  // namespace rangemap::io::detail
