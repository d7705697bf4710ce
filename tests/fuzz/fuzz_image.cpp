// libFuzzer target: any bytes given to the image decoder are an image or a std::runtime_error
// saying why not, in every mode; never a crash, a hang or an allocation the size fields ask for.
#include <rangemap/observation/ImageFiles.h>

#include <stdexcept>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  for (const auto mode : {rangemap::ImageMode::unchanged, rangemap::ImageMode::grey, rangemap::ImageMode::colour}) {
    try {
      const cv::Mat img = rangemap::decodeImage(bytes, mode);
      if (img.empty()) __builtin_trap();  // decoding succeeds with pixels or throws
    } catch (const std::runtime_error&) {
    }
  }
  return 0;
}
