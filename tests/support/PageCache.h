#pragma once

// What the kernel's page cache holds of a file, for the read-ahead tests and benchmark: a file
// can be dropped from it (its clean pages, which needs no privileges) as it is for a log on disk
// not read lately, and its cached share read back (mincore).

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

namespace rangemap::test {

/// Drops the file's clean pages from the page cache (POSIX_FADV_DONTNEED).
inline void dropFromPageCache(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fdatasync(fd);  // pages still dirty (a file just written) would stay
  (void)::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
  ::close(fd);
}

/// The share of the file's pages in the page cache, 0 to 1 (mincore of a mapping of it; the
/// mapping reads nothing). 0 for a missing or empty file.
inline double pageCacheShare(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0;
  struct stat st {};
  double share = 0;
  if (::fstat(fd, &st) == 0 && st.st_size > 0) {
    const std::size_t bytes = static_cast<std::size_t>(st.st_size);
    void* map = ::mmap(nullptr, bytes, PROT_READ, MAP_SHARED, fd, 0);
    if (map != MAP_FAILED) {
      const std::size_t page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
      std::vector<unsigned char> in_core((bytes + page - 1) / page);
      if (::mincore(map, bytes, in_core.data()) == 0) {
        std::size_t cached = 0;
        for (unsigned char c : in_core) cached += c & 1u;
        share = static_cast<double>(cached) / static_cast<double>(in_core.size());
      }
      ::munmap(map, bytes);
    }
  }
  ::close(fd);
  return share;
}

/// Drops every file under the folder from the page cache; false when some stay cached (a
/// filesystem whose cache keeps them: nothing about read-ahead can be observed there).
inline bool dropFolderFromPageCache(const std::filesystem::path& folder) {
  bool dropped = true;
  for (const auto& e : std::filesystem::recursive_directory_iterator(folder)) {
    if (!e.is_regular_file()) continue;
    dropFromPageCache(e.path().string());
    dropped = dropped && pageCacheShare(e.path().string()) < 0.5;
  }
  return dropped;
}

/// The names of the files in the folder (not below it) that are mostly in the page cache, sorted.
inline std::vector<std::string> cachedFilesIn(const std::filesystem::path& folder) {
  std::vector<std::string> cached;
  for (const auto& e : std::filesystem::directory_iterator(folder)) {
    if (e.is_regular_file() && pageCacheShare(e.path().string()) > 0.5) cached.push_back(e.path().filename().string());
  }
  std::sort(cached.begin(), cached.end());
  return cached;
}

/// Waits until the whole file is in the page cache (an asynchronous read-ahead finishing), at
/// most `patience`; whether it got there.
inline bool waitUntilCached(const std::string& path, std::chrono::milliseconds patience = std::chrono::seconds(10)) {
  const auto give_up = std::chrono::steady_clock::now() + patience;
  while (pageCacheShare(path) < 1.0) {
    if (std::chrono::steady_clock::now() > give_up) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

}  // namespace rangemap::test
