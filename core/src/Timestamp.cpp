#include <rangemap/core/Timestamp.h>

#include <cmath>

namespace rangemap {
namespace {
// Seconds from the Windows FILETIME epoch (1601-01-01) to the Unix epoch.
constexpr double kEpochOffsetSeconds = 11644473600.0;
}  // namespace

TTimeStamp timestampFromUnixSeconds(double unix_seconds) {
  return static_cast<TTimeStamp>(std::llround((unix_seconds + kEpochOffsetSeconds) * 1e7));
}

double timestampToUnixSeconds(TTimeStamp t) {
  // Split into whole seconds and ticks so large tick counts keep microsecond precision.
  const double whole = static_cast<double>(t / 10000000ULL) - kEpochOffsetSeconds;
  return whole + static_cast<double>(t % 10000000ULL) * 1e-7;
}

}  // namespace rangemap
