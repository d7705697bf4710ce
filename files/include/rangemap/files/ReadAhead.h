#pragma once

#include <string>

namespace rangemap {

/// Asks the kernel to start reading the file into its page cache (POSIX_FADV_WILLNEED) and
/// returns at once. A reader that knows which files come next (a folder of depth images or
/// LiDAR scans) calls it a few frames ahead, so that a frame's read finds its bytes in memory
/// instead of waiting for the disk, as it would for every file of a log that is not cached
/// (the kernel's own read-ahead works within one file, never across files). Only a hint: a file
/// that cannot be opened is left for the real read to report.
void adviseWillRead(const std::string& path) noexcept;

}  // namespace rangemap
