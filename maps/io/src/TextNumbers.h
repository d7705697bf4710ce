#pragma once

// Numbers in the ASCII forms of .pcd and .ply, written straight into the file's buffer.
#include <rangemap/files/AtomicFile.h>

#include <charconv>
#include <limits>
#include <cstdint>
#include <type_traits>

namespace rangemap::io::detail {

/// A float or double as printf's %.{max_digits10}g writes it, which is what PCL's writeASCII
/// and an ostream of that precision print (round-trip: pcl#4842, Open3D#4995); "nan" for every
/// NaN (to_chars would write "-nan" for a negative one).
template <class T>
void writeRoundTrip(AtomicFileWriter& out, T v) {
  static_assert(std::is_floating_point_v<T>);
  if (v != v) {
    out.write("nan");
    return;
  }
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, std::numeric_limits<T>::max_digits10);
  out.write(buf, static_cast<std::size_t>(r.ptr - buf));
}

inline void writeInteger(AtomicFileWriter& out, std::uint32_t v) {
  char buf[16];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.write(buf, static_cast<std::size_t>(r.ptr - buf));
}

}  // namespace rangemap::io::detail
