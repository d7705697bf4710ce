#include <rangemap/observation/IntensityColourSampler.h>

#include <opencv2/core.hpp>

#include <cmath>
#include <stdexcept>

namespace rangemap {

IntensityColourSampler::IntensityColourSampler(const Observation3DRangeScan& obs)
    : image_(obs.intensityImage),
      camera_(obs.cameraParamsIntensity),
      same_pixel_(obs.doDepthAndIntensityCamerasCoincide()),
      depth_in_intensity_(obs.relativePoseIntensityWRTDepth.inverse()) {
  if (!obs.hasIntensityImage || image_.empty()) throw std::logic_error("no intensity image to take colours from");
  if (!same_pixel_ && !camera_.isValid()) {
    throw std::invalid_argument("the cameras do not coincide and cameraParamsIntensity is not set");
  }
  const int t = image_.type();
  if (t != CV_8UC1 && t != CV_16UC1 && t != CV_8UC3 && t != CV_8UC4) {
    throw std::invalid_argument("intensityImage: unsupported pixel type " + std::to_string(t));
  }
}

std::optional<RGB8> IntensityColourSampler::operator()(const Eigen::Vector3f& p, int row, int col) const {
  long r = row, c = col;
  if (!same_pixel_ || row < 0 || col < 0) {
    const Eigen::Vector3d q = depth_in_intensity_.composePoint(p.cast<double>());
    if (!(q.z() > 0)) return std::nullopt;
    c = std::lround(camera_.cx + camera_.fx * q.x() / q.z());
    r = std::lround(camera_.cy + camera_.fy * q.y() / q.z());
  }
  if (r < 0 || c < 0 || r >= image_.rows || c >= image_.cols) return std::nullopt;
  const int ri = static_cast<int>(r), ci = static_cast<int>(c);
  switch (image_.type()) {
    case CV_8UC1: {
      const auto g = image_.at<std::uint8_t>(ri, ci);
      return RGB8{g, g, g};
    }
    case CV_16UC1: {
      const auto g = static_cast<std::uint8_t>(image_.at<std::uint16_t>(ri, ci) >> 8);
      return RGB8{g, g, g};
    }
    case CV_8UC3: {
      const auto& v = image_.at<cv::Vec3b>(ri, ci);
      return RGB8{v[2], v[1], v[0]};
    }
    default: {
      const auto& v = image_.at<cv::Vec4b>(ri, ci);
      return RGB8{v[2], v[1], v[0]};
    }
  }
}

}  // namespace rangemap
