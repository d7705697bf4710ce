#pragma once

#include <cstdint>

namespace rangemap {

/// Timestamps as MRPT stores them: 100-ns ticks since 1601-01-01 00:00 UTC; 0 means "invalid".
using TTimeStamp = std::uint64_t;

/// Converts Unix time in seconds to a TTimeStamp (rounded to the nearest tick).
TTimeStamp timestampFromUnixSeconds(double unix_seconds);

/// Converts a TTimeStamp to Unix time in seconds.
double timestampToUnixSeconds(TTimeStamp t);

}  // namespace rangemap
