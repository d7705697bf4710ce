#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

namespace rangemap::fuzz {

/// This process's scratch name, in /dev/shm when there is one (no disk traffic).
inline const std::string& scratchPath() {
  static const std::string path = (access("/dev/shm", W_OK) == 0 ? std::string("/dev/shm") : std::string("/tmp")) +
                                  "/rangemap-fuzz-" + std::to_string(getpid());
  return path;
}

/// The readers take file names, so each input goes through one scratch file.
inline const std::string& writeInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = scratchPath();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  return path;
}

}  // namespace rangemap::fuzz
