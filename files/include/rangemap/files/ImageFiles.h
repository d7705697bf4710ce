#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace rangemap {

/// The pixel layout a decoded image is handed back in, as OpenCV's cv::IMREAD_* flags give it.
enum class ImageMode {
  unchanged,  ///< its own bit depth (8 or 16) and channels: grey, BGR or BGRA (grey+alpha as BGRA)
  grey,       ///< one 8-bit channel
  colour,     ///< three 8-bit channels, BGR
};

/// The largest image accepted, a side: a corrupt size field is refused before any pixel is
/// allocated.
inline constexpr int kMaxImageSide = 65535;
/// The largest image accepted, in pixels (2^28: a 16384 × 16384 image).
inline constexpr std::uint64_t kMaxImagePixels = std::uint64_t{1} << 28;

/// Decodes PNG or JPEG bytes (told apart by their signatures) with libpng or libjpeg-turbo, the
/// libraries OpenCV's own codecs use, so pixels come out as cv::imdecode gives them. rangemap
/// does not call OpenCV's imgcodecs: Debian's build of it loads about 140 shared libraries
/// (GDAL, DICOM, video codecs) into every process that links it (bench_image_files times a
/// fresh process decoding one depth PNG with and without it). Common PNG layouts
/// are inflated with libdeflate instead (same pixels, half the time; see PngFastPath.h). Throws
/// std::runtime_error saying what is wrong (truncated data, unknown format, an implausible size).
cv::Mat decodeImage(std::span<const std::uint8_t> bytes, ImageMode mode);

/// Reads and decodes a PNG or JPEG file. Throws FileError naming the path.
cv::Mat readImageFile(const std::string& path, ImageMode mode);

/// The same, into `out`: where `out` already holds an image of the file's size and type its
/// pixels are written over (cv::Mat::create's rule), so a reader that decodes frame after frame
/// into one image allocates nothing after the first. `out` must not share its pixels with
/// another image. Why: a fresh image's memory is faulted in under the allocator's lock, where
/// another thread waiting for the lock waits for the kernel to clear the page.
void readImageFile(const std::string& path, ImageMode mode, cv::Mat& out);

/// The PNG encoding of an 8-bit grey, BGR or BGRA image or a 16-bit grey one. Throws
/// std::invalid_argument for any other pixel type.
std::vector<std::uint8_t> encodePng(const cv::Mat& image);

}  // namespace rangemap
