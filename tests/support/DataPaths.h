#pragma once

// Where tests and benchmarks find their inputs (RANGEMAP_DATA_DIR and RANGEMAP_SHARED_DATA_DIR
// come from the rangemap_fixtures target).
#include <filesystem>
#include <string>

namespace rangemap::test {

/// The project's own sample data (always present).
inline std::filesystem::path projectData(const std::string& relative) {
  return std::filesystem::path(RANGEMAP_DATA_DIR) / relative;
}

/// A recorded file: the project's own copy when it ships one (data/, e.g. the small MRPT
/// rawlogs), else the shared recorded data beside the checkout (folders always from there);
/// empty when neither is there.
inline std::filesystem::path sharedData(const std::string& relative) {
  const auto own = projectData(relative);
  if (std::filesystem::is_regular_file(own)) return own;
  const auto p = std::filesystem::path(RANGEMAP_SHARED_DATA_DIR) / relative;
  return std::filesystem::exists(p) ? p : std::filesystem::path();
}

}  // namespace rangemap::test
