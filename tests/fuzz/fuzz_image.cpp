// libFuzzer target: any bytes given to the image decoder are an image or a std::runtime_error
// saying why not, in every mode; never a crash, a hang or an allocation the size fields ask for.
// Whenever the libdeflate PNG path takes the bytes, libpng must decode them to the same pixels.
#include "PngFastPath.h"

#include <rangemap/files/ImageFiles.h>

#include <cstring>
#include <stdexcept>

namespace {

bool samePixels(const cv::Mat& a, const cv::Mat& b) {
  if (a.type() != b.type() || a.size() != b.size()) return false;
  for (int r = 0; r < a.rows; ++r) {
    if (std::memcmp(a.ptr(r), b.ptr(r), a.cols * a.elemSize()) != 0) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  for (const auto mode : {rangemap::ImageMode::unchanged, rangemap::ImageMode::grey, rangemap::ImageMode::colour}) {
    try {
      const cv::Mat img = rangemap::decodeImage(bytes, mode);
      if (img.empty()) __builtin_trap();  // decoding succeeds with pixels or throws
    } catch (const std::runtime_error&) {
    }
  }
  cv::Mat fast;
  if (rangemap::detail::decodePngFast(bytes, fast)) {
    cv::Mat reference;
    try {
      reference = rangemap::detail::decodePngWithLibpng(bytes);
    } catch (const std::runtime_error&) {
      __builtin_trap();  // the fast path accepted what libpng rejects
    }
    if (!samePixels(fast, reference)) __builtin_trap();
  }
  return 0;
}
