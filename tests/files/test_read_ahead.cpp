#include <PageCache.h>
#include <TestData.h>
#include <rangemap/files/ReadAhead.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace rangemap {
namespace {

using test::dropFromPageCache;
using test::pageCacheShare;
using test::TempDir;
using test::waitUntilCached;

/// A file of `bytes` bytes, written and dropped from the page cache; false when this filesystem
/// keeps it cached anyway (then nothing here can be observed).
bool writeUncachedFile(const std::string& path, std::size_t bytes) {
  std::vector<char> data(bytes);
  for (std::size_t i = 0; i < bytes; ++i) data[i] = static_cast<char>(i * 7 + 3);
  std::ofstream(path, std::ios::binary).write(data.data(), static_cast<std::streamsize>(bytes));
  dropFromPageCache(path);
  return pageCacheShare(path) < 0.5;
}

TEST(ReadAhead, BringsAFileDroppedFromThePageCacheBackIntoIt) {
  TempDir dir;
  const std::string file = dir.str("scan.bin");
  if (!writeUncachedFile(file, std::size_t{3} << 20))
    GTEST_SKIP() << "the page cache here keeps the file: nothing to observe";
  adviseWillRead(file);
  EXPECT_TRUE(waitUntilCached(file)) << "cached share " << pageCacheShare(file);
}

TEST(ReadAhead, LeavesOtherFilesAlone) {
  TempDir dir;
  const std::string advised = dir.str("a.bin"), other = dir.str("b.bin");
  if (!writeUncachedFile(advised, 1 << 20) || !writeUncachedFile(other, 1 << 20))
    GTEST_SKIP() << "the page cache here keeps the files";
  adviseWillRead(advised);
  ASSERT_TRUE(waitUntilCached(advised));
  EXPECT_LT(pageCacheShare(other), 0.5);
}

TEST(ReadAhead, AFileThatCannotBeReadIsLeftForTheReadToReport) {
  TempDir dir;
  adviseWillRead(dir.str("missing.png"));  // nothing happens, nothing is thrown
  adviseWillRead(dir.str());               // a folder: nothing to read ahead
  adviseWillRead("");
  EXPECT_FALSE(std::filesystem::exists(dir.str("missing.png")));
}

}  // namespace
}  // namespace rangemap
