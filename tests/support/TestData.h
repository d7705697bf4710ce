#pragma once

#include <DataPaths.h>

#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace rangemap::test {

/// Writes bytes to a file as they are (test inputs, damaged or hand-made).
inline void writeFileBytes(const std::string& path, const std::uint8_t* data, std::size_t n) {
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(n));
}
inline void writeFileBytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  writeFileBytes(path, bytes.data(), bytes.size());
}
inline void writeFileBytes(const std::string& path, const std::string& bytes) {
  writeFileBytes(path, reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

/// Whether this process has mapped a file whose path holds `library` (a module loaded on use).
inline bool processHolds(const std::string& library) {
  std::ifstream maps("/proc/self/maps");
  for (std::string line; std::getline(maps, line);) {
    if (line.find(library) != std::string::npos) return true;
  }
  return false;
}

/// A file's bytes as they are on disk.
inline std::string readFileBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The decompressed bytes of a gzip (or plain) file, read with zlib independently of the project.
inline std::vector<std::uint8_t> readGzipFile(const std::string& path) {
  gzFile f = gzopen(path.c_str(), "rb");
  std::vector<std::uint8_t> out;
  if (!f) return out;
  std::uint8_t buf[1 << 16];
  int n;
  while ((n = gzread(f, buf, sizeof buf)) > 0) out.insert(out.end(), buf, buf + n);
  gzclose(f);
  return out;
}

/// A fresh empty folder under the system temporary directory, removed at destruction.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("rangemap-") + (info ? info->test_suite_name() : "test") + "-" +
                       (info ? info->name() : "x");
    for (char& ch : name) {
      if (ch == '/') ch = '_';
    }
    // The process id too: two test runs on one machine (a CI clone beside a working tree) must
    // not share, and remove, each other's folders.
    path_ = std::filesystem::temp_directory_path() / (name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::string str(const std::string& file = "") const { return (path_ / file).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace rangemap::test

/// Skips the current test with a visible message when shared data is missing.
#define RANGEMAP_REQUIRE_SHARED_DATA(path_var, relative)                                   \
  const auto path_var = ::rangemap::test::sharedData(relative);                           \
  if (path_var.empty()) {                                                                  \
    GTEST_SKIP() << "shared data '" << (relative) << "' not found beside the checkout (" \
                 << RANGEMAP_SHARED_DATA_DIR << "); skipping";                            \
  }
