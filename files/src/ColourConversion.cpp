#include <rangemap/files/ColourConversion.h>

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace rangemap {
namespace {

void checkEightBit(const cv::Mat& image, std::initializer_list<int> channels, const char* what) {
  bool fits = image.depth() == CV_8U;
  bool counted = false;
  for (int c : channels) counted |= image.channels() == c;
  if (!fits || !counted) throw std::invalid_argument(std::string(what) + ": unexpected image type " + std::to_string(image.type()));
}

/// Out's channel k is image's channel from[k].
template <std::size_t N>
cv::Mat mixed(const cv::Mat& image, const std::array<int, N>& from) {
  cv::Mat out(image.size(), CV_8UC(int(N)));
  std::array<int, 2 * N> pairs{};
  for (std::size_t k = 0; k < N; ++k) pairs[2 * k] = from[k], pairs[2 * k + 1] = int(k);
  cv::mixChannels(&image, 1, &out, 1, pairs.data(), N);
  return out;
}

// BT.601's 0.114, 0.587 and 0.299 in 15-bit fixed point, rounded so that they sum to 1 << 15:
// the weights cvtColor's 8-bit path uses (found equal for all 2^24 colours by the test).
constexpr int kBlue = 3735, kGreen = 19235, kRed = 9798, kShift = 15;

}  // namespace

cv::Mat swapRedAndBlue(const cv::Mat& image) {
  checkEightBit(image, {3}, "swapRedAndBlue");
  return mixed<3>(image, {2, 1, 0});
}

cv::Mat bgrOf(const cv::Mat& image) {
  checkEightBit(image, {1, 4}, "bgrOf");
  return image.channels() == 1 ? mixed<3>(image, {0, 0, 0}) : mixed<3>(image, {0, 1, 2});
}

cv::Mat greyOf(const cv::Mat& image) {
  checkEightBit(image, {3, 4}, "greyOf");
  const int step = image.channels();
  cv::Mat out(image.size(), CV_8UC1);
  for (int r = 0; r < image.rows; ++r) {
    const std::uint8_t* in = image.ptr<std::uint8_t>(r);
    std::uint8_t* grey = out.ptr<std::uint8_t>(r);
    for (int c = 0; c < image.cols; ++c, in += step) {
      grey[c] = static_cast<std::uint8_t>((in[0] * kBlue + in[1] * kGreen + in[2] * kRed + (1 << (kShift - 1))) >> kShift);
    }
  }
  return out;
}

}  // namespace rangemap
