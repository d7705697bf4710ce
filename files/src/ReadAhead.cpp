#include <rangemap/files/ReadAhead.h>

#include <fcntl.h>
#include <unistd.h>

namespace rangemap {

void adviseWillRead(const std::string& path) noexcept {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::posix_fadvise(fd, 0, 0, POSIX_FADV_WILLNEED);  // the read-ahead keeps going after close
  ::close(fd);
}

}  // namespace rangemap
