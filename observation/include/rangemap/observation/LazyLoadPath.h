#pragma once

#include <string>

namespace rangemap {

/// The process-wide folder against which relative external file names (images, points, range
/// files of delayed-load observations) are resolved when an observation has no base of its own:
/// MRPT's mrpt::io::getLazyLoadPathBase(). Default ".". Thread-safe.
std::string getLazyLoadPathBase();
void setLazyLoadPathBase(const std::string& path);

/// `file` if it is absolute ("/…" or "X:\…"), otherwise base + "/" + file (MRPT's rule).
std::string resolveLazyLoadPath(const std::string& base, const std::string& file);

}  // namespace rangemap
