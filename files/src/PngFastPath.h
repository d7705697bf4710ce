#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <span>

namespace rangemap::detail {

/// Decodes the PNGs range and camera logs hold (non-interlaced, 8- or 16-bit grey, RGB or RGBA,
/// no transparency key) with libdeflate, into what the libpng decoder gives for them: BGR(A)
/// channel order and host-order 16-bit samples. Returns false (`out` unspecified) for any other
/// layout and for anything amiss (a bad CRC, short or excess image data, a bad filter byte): the
/// libpng decoder then decodes or rejects the image, so it stays the authority on every edge case.
///
/// Why not libpng alone: decoding was the largest single cost of building a map from a TUM log
/// (about a third of map-build's CPU time in a profile); libdeflate inflates faster than zlib, and
/// libpng unfilters and swaps 16-bit rows one call at a time. bench_image_files times both.
bool decodePngFast(std::span<const std::uint8_t> bytes, cv::Mat& out);

/// The libpng decoder alone, in ImageMode::unchanged: what decodeImage uses for every PNG the
/// fast path declines, and the reference the tests and the fuzzer hold the fast path to. Throws
/// std::runtime_error as decodeImage does.
cv::Mat decodePngWithLibpng(std::span<const std::uint8_t> bytes);

}  // namespace rangemap::detail
