#include <rangemap/observation/Observation3DRangeScan.h>

#include <stdexcept>
#include <string>

namespace rangemap {
namespace {

void checkRoi(unsigned r1, unsigned r2, unsigned c1, unsigned c2, Eigen::Index rows, Eigen::Index cols) {
  if (!(r1 < r2 && r2 <= rows && c1 < c2 && c2 <= cols)) {
    throw std::out_of_range("getZoneAsObs: region rows [" + std::to_string(r1) + "," +
                            std::to_string(r2) + ") x cols [" + std::to_string(c1) + "," +
                            std::to_string(c2) + ") is empty or outside the " + std::to_string(rows) +
                            "x" + std::to_string(cols) + " image");
  }
}

TCamera shiftedCamera(TCamera cam, unsigned r1, unsigned r2, unsigned c1, unsigned c2) {
  cam.cx -= c1;
  cam.cy -= r1;
  cam.ncols = c2 - c1;
  cam.nrows = r2 - r1;
  return cam;
}

cv::Mat cropImage(const cv::Mat& img, unsigned r1, unsigned r2, unsigned c1, unsigned c2) {
  if (img.empty()) return {};
  const cv::Rect roi(static_cast<int>(c1), static_cast<int>(r1), static_cast<int>(c2 - c1),
                     static_cast<int>(r2 - r1));
  if ((roi & cv::Rect(0, 0, img.cols, img.rows)) != roi) {
    throw std::out_of_range("getZoneAsObs: region is outside an image of " + std::to_string(img.cols) +
                            "x" + std::to_string(img.rows));
  }
  return img(roi).clone();
}

}  // namespace

void Observation3DRangeScan::getZoneAsObs(Observation3DRangeScan& obs, const unsigned int& r1,
                                          const unsigned int& r2, const unsigned int& c1,
                                          const unsigned int& c2) const {
  load();
  const Eigen::Index rows = hasRangeImage ? rangeImage.rows() : cameraParams.nrows;
  const Eigen::Index cols = hasRangeImage ? rangeImage.cols() : cameraParams.ncols;
  checkRoi(r1, r2, c1, c2, rows, cols);

  // Copy the scalar fields and calibration first; the bulk fields are rebuilt below.
  Observation3DRangeScan zone;
  zone.range_is_depth = range_is_depth;
  zone.rangeUnits = rangeUnits;
  zone.intensityImageChannel = intensityImageChannel;
  zone.cameraParams = shiftedCamera(cameraParams, r1, r2, c1, c2);
  zone.cameraParamsIntensity = doDepthAndIntensityCamerasCoincide()
                                   ? shiftedCamera(cameraParamsIntensity, r1, r2, c1, c2)
                                   : cameraParamsIntensity;
  zone.relativePoseIntensityWRTDepth = relativePoseIntensityWRTDepth;
  zone.maxRange = maxRange;
  zone.sensorPose = sensorPose;
  zone.stdError = stdError;
  zone.timestamp = timestamp;
  zone.sensorLabel = sensorLabel;

  zone.hasRangeImage = hasRangeImage;
  if (hasRangeImage) zone.rangeImage = rangeImage.block(r1, c1, r2 - r1, c2 - c1);
  zone.hasIntensityImage = hasIntensityImage;
  if (hasIntensityImage) zone.intensityImage = cropImage(intensityImage, r1, r2, c1, c2);
  zone.hasConfidenceImage = hasConfidenceImage;
  if (hasConfidenceImage) zone.confidenceImage = cropImage(confidenceImage, r1, r2, c1, c2);
  for (const auto& [name, layer] : rangeImageOtherLayers) {
    if (layer.rows() == rows && layer.cols() == cols) zone.rangeImageOtherLayers[name] = layer.block(r1, c1, r2 - r1, c2 - c1);
  }
  if (pixelLabels && pixelLabels->rows() == rows && pixelLabels->cols() == cols) {
    zone.pixelLabels.emplace(pixelLabels->bitfield_bytes);
    zone.pixelLabels->bits = pixelLabels->bits.block(r1, c1, r2 - r1, c2 - c1);
    zone.pixelLabels->names = pixelLabels->names;
  }

  zone.hasPoints3D = hasPoints3D;
  if (hasPoints3D) {
    const std::size_t n = points3D_x.size();
    const bool organised = n == static_cast<std::size_t>(rows * cols);
    if (!organised && points3D_idxs_x.size() != n) {
      throw std::logic_error("getZoneAsObs: the cloud is neither organised nor has pixel indices");
    }
    const bool colour = pointsHaveColour();
    for (std::size_t i = 0; i < n; ++i) {
      const auto r = organised ? static_cast<unsigned>(i / static_cast<std::size_t>(cols)) : points3D_idxs_y[i];
      const auto c = organised ? static_cast<unsigned>(i % static_cast<std::size_t>(cols)) : points3D_idxs_x[i];
      if (r < r1 || r >= r2 || c < c1 || c >= c2) continue;
      zone.points3D_x.push_back(points3D_x[i]);
      zone.points3D_y.push_back(points3D_y[i]);
      zone.points3D_z.push_back(points3D_z[i]);
      zone.points3D_idxs_x.push_back(static_cast<std::uint16_t>(c - c1));
      zone.points3D_idxs_y.push_back(static_cast<std::uint16_t>(r - r1));
      if (colour) zone.points3D_rgb.push_back(points3D_rgb[i]);
      if (points3D_intensity.size() == n) zone.points3D_intensity.push_back(points3D_intensity[i]);
    }
  }
  obs.swap(zone);
}

}  // namespace rangemap
