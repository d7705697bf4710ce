#include <rangemap/observation/Observation3DRangeScan.h>

#include <rangemap/observation/ExternalStorageFiles.h>
#include <rangemap/observation/LazyLoadPath.h>
#include <rangemap/files/FileError.h>
#include <rangemap/files/ImageFiles.h>
#include <rangemap/observation/ObservationMemoryPool.h>

#include <utility>

namespace rangemap {

Observation3DRangeScan::Observation3DRangeScan()
    : relativePoseIntensityWRTDepth(opticalFrameInSensorFrame()) {}

Observation3DRangeScan::~Observation3DRangeScan() { releaseBuffersToPool(); }

Observation3DRangeScan::Observation3DRangeScan(const Observation3DRangeScan&) = default;
Observation3DRangeScan::Observation3DRangeScan(Observation3DRangeScan&&) noexcept = default;
Observation3DRangeScan& Observation3DRangeScan::operator=(const Observation3DRangeScan&) = default;
Observation3DRangeScan& Observation3DRangeScan::operator=(Observation3DRangeScan&&) noexcept = default;

void Observation3DRangeScan::releaseBuffersToPool() noexcept {
  auto& pool = detail::ObservationMemoryPool::instance();
  pool.givePoints({std::move(points3D_x), std::move(points3D_y), std::move(points3D_z),
                   std::move(points3D_idxs_x), std::move(points3D_idxs_y)});
  pool.giveRangeImage(std::move(rangeImage));
}

Observation3DRangeScan Observation3DRangeScan::ofSensorPoints(std::size_t n, const Pose3D& sensorPose, TTimeStamp timestamp,
                                                              const std::string& sensorLabel, float maxRange) {
  Observation3DRangeScan out;
  out.resizePoints3DVectors(n);
  out.points3D_idxs_x.clear();
  out.points3D_idxs_y.clear();
  out.hasPoints3D = true;
  out.hasRangeImage = false;
  out.maxRange = maxRange;
  out.sensorPose = sensorPose;
  out.timestamp = timestamp;
  out.sensorLabel = sensorLabel;
  return out;
}

void Observation3DRangeScan::resizePoints3DVectors(std::size_t nPoints) {
  if (points3D_x.capacity() < nPoints) {
    if (auto pooled = detail::ObservationMemoryPool::instance().takePoints(nPoints)) {
      points3D_x.swap(pooled->x);
      points3D_y.swap(pooled->y);
      points3D_z.swap(pooled->z);
      points3D_idxs_x.swap(pooled->idx_x);
      points3D_idxs_y.swap(pooled->idx_y);
    }
  }
  points3D_x.resize(nPoints);
  points3D_y.resize(nPoints);
  points3D_z.resize(nPoints);
  points3D_idxs_x.resize(nPoints);
  points3D_idxs_y.resize(nPoints);
  if (pointsHaveColour()) points3D_rgb.resize(nPoints);
  if (!points3D_intensity.empty()) points3D_intensity.resize(nPoints);
}

void Observation3DRangeScan::rangeImage_setSize(int HEIGHT, int WIDTH) {
  if (rangeImage.size() != static_cast<Eigen::Index>(HEIGHT) * WIDTH) {
    if (auto pooled = detail::ObservationMemoryPool::instance().takeRangeImage(HEIGHT, WIDTH)) {
      rangeImage.swap(*pooled);
    }
  }
  rangeImage.resize(HEIGHT, WIDTH);  // keeps the buffer when the element count is unchanged
}

// ---- external storage ----------------------------------------------------------------------

std::string Observation3DRangeScan::resolveExternalPath(const std::string& file) const {
  return resolveLazyLoadPath(m_external_base_dir.empty() ? getLazyLoadPathBase() : m_external_base_dir,
                             file);
}

void Observation3DRangeScan::points3D_getExternalStorageFileAbsolutePath(std::string& out_path) const {
  out_path = resolveExternalPath(m_points3D_external_file);
}

std::string Observation3DRangeScan::points3D_getExternalStorageFileAbsolutePath() const {
  return resolveExternalPath(m_points3D_external_file);
}

void Observation3DRangeScan::rangeImage_getExternalStorageFileAbsolutePath(std::string& out_path) const {
  out_path = resolveExternalPath(m_rangeImage_external_file);
}

std::string Observation3DRangeScan::rangeImage_getExternalStorageFileAbsolutePath() const {
  return resolveExternalPath(m_rangeImage_external_file);
}

void Observation3DRangeScan::points3D_convertToExternalStorage(const std::string& fileName,
                                                               const std::string& use_this_base_dir) {
  load();
  writeExternalPointsFile(resolveLazyLoadPath(use_this_base_dir, fileName), points3D_x, points3D_y,
                          points3D_z);
  m_external_base_dir = use_this_base_dir;
  points3D_setExternalStorage(fileName);
  unload();
}

void Observation3DRangeScan::points3D_setExternalStorage(const std::string& fileName) {
  m_points3D_external_stored = true;
  m_points3D_external_file = fileName;
  m_points3D_loaded = false;
  hasPoints3D = true;
}

void Observation3DRangeScan::rangeImage_convertToExternalStorage(const std::string& fileName,
                                                                 const std::string& use_this_base_dir) {
  load();
  writeExternalRangeFile(resolveLazyLoadPath(use_this_base_dir, fileName), rangeImage, rangeUnits);
  m_external_base_dir = use_this_base_dir;
  rangeImage_setExternalStorage(fileName, RangeFileEncoding::units_uint16);
  unload();
}

void Observation3DRangeScan::rangeImage_setExternalStorage(const std::string& fileName,
                                                           RangeFileEncoding encoding) {
  m_rangeImage_external_stored = true;
  m_rangeImage_external_file = fileName;
  m_rangeImage_external_encoding = encoding;
  m_rangeImage_loaded = false;
  hasRangeImage = true;
}

void Observation3DRangeScan::intensityImage_setExternalStorage(const std::string& fileName) {
  m_intensity_external_file = fileName;
  hasIntensityImage = true;
  intensityImage.release();
}

void Observation3DRangeScan::confidenceImage_setExternalStorage(const std::string& fileName) {
  m_confidence_external_file = fileName;
  hasConfidenceImage = true;
  confidenceImage.release();
}

void Observation3DRangeScan::load() const {
  // MRPT's load() is const and fills the delayed-load fields in place; so does this one.
  auto& self = const_cast<Observation3DRangeScan&>(*this);
  if (m_points3D_external_stored && !m_points3D_loaded) {
    readExternalPointsFile(points3D_getExternalStorageFileAbsolutePath(), self.points3D_x,
                           self.points3D_y, self.points3D_z);
    // External files carry no pixel indices or colours.
    self.points3D_idxs_x.assign(points3D_x.size(), 0);
    self.points3D_idxs_y.assign(points3D_x.size(), 0);
    self.points3D_rgb.clear();
    self.points3D_intensity.clear();
    m_points3D_loaded = true;
  }
  if (m_rangeImage_external_stored && !m_rangeImage_loaded) {
    self.rangeImage = readExternalRangeFile(rangeImage_getExternalStorageFileAbsolutePath(),
                                            m_rangeImage_external_encoding, rangeUnits);
    m_rangeImage_loaded = true;
  }
  if (!m_intensity_external_file.empty() && intensityImage.empty()) {
    self.intensityImage = readImageFile(resolveExternalPath(m_intensity_external_file), ImageMode::unchanged);
  }
  if (!m_confidence_external_file.empty() && confidenceImage.empty()) {
    self.confidenceImage = readImageFile(resolveExternalPath(m_confidence_external_file), ImageMode::grey);
  }
}

void Observation3DRangeScan::unload() {
  if (m_points3D_external_stored) {
    for (auto* v : {&points3D_x, &points3D_y, &points3D_z}) std::vector<float>().swap(*v);
    for (auto* v : {&points3D_idxs_x, &points3D_idxs_y}) std::vector<std::uint16_t>().swap(*v);
    std::vector<RGB8>().swap(points3D_rgb);
    std::vector<float>().swap(points3D_intensity);
    m_points3D_loaded = false;
  }
  if (m_rangeImage_external_stored) {
    rangeImage = RangeImage();
    m_rangeImage_loaded = false;
  }
  if (!m_intensity_external_file.empty()) intensityImage.release();
  if (!m_confidence_external_file.empty()) confidenceImage.release();
}

// ---- poses and copies ----------------------------------------------------------------------

bool Observation3DRangeScan::doDepthAndIntensityCamerasCoincide() const {
  return relativePoseIntensityWRTDepth.isApprox(opticalFrameInSensorFrame(), 1e-7);
}

void Observation3DRangeScan::swap(Observation3DRangeScan& o) noexcept {
  using std::swap;
  swap(hasPoints3D, o.hasPoints3D);
  points3D_x.swap(o.points3D_x);
  points3D_y.swap(o.points3D_y);
  points3D_z.swap(o.points3D_z);
  points3D_idxs_x.swap(o.points3D_idxs_x);
  points3D_idxs_y.swap(o.points3D_idxs_y);
  points3D_rgb.swap(o.points3D_rgb);
  points3D_intensity.swap(o.points3D_intensity);
  freeRayEnds.swap(o.freeRayEnds);
  swap(hasRangeImage, o.hasRangeImage);
  rangeImage.swap(o.rangeImage);
  swap(range_is_depth, o.range_is_depth);
  swap(rangeUnits, o.rangeUnits);
  rangeImageOtherLayers.swap(o.rangeImageOtherLayers);
  pixelLabels.swap(o.pixelLabels);
  swap(hasIntensityImage, o.hasIntensityImage);
  cv::swap(intensityImage, o.intensityImage);
  swap(intensityImageChannel, o.intensityImageChannel);
  swap(hasConfidenceImage, o.hasConfidenceImage);
  cv::swap(confidenceImage, o.confidenceImage);
  swap(cameraParams, o.cameraParams);
  swap(cameraParamsIntensity, o.cameraParamsIntensity);
  swap(relativePoseIntensityWRTDepth, o.relativePoseIntensityWRTDepth);
  swap(maxRange, o.maxRange);
  swap(sensorPose, o.sensorPose);
  swap(stdError, o.stdError);
  swap(timestamp, o.timestamp);
  sensorLabel.swap(o.sensorLabel);
  swap(m_points3D_external_stored, o.m_points3D_external_stored);
  m_points3D_external_file.swap(o.m_points3D_external_file);
  swap(m_rangeImage_external_stored, o.m_rangeImage_external_stored);
  m_rangeImage_external_file.swap(o.m_rangeImage_external_file);
  swap(m_rangeImage_external_encoding, o.m_rangeImage_external_encoding);
  m_external_base_dir.swap(o.m_external_base_dir);
  m_intensity_external_file.swap(o.m_intensity_external_file);
  m_confidence_external_file.swap(o.m_confidence_external_file);
  swap(m_points3D_loaded, o.m_points3D_loaded);
  swap(m_rangeImage_loaded, o.m_rangeImage_loaded);
}

std::unique_ptr<Observation3DRangeScan> Observation3DRangeScan::clone() const {
  auto copy = std::make_unique<Observation3DRangeScan>(*this);
  // cv::Mat copies share pixels; a clone must not.
  copy->intensityImage = intensityImage.clone();
  copy->confidenceImage = confidenceImage.clone();
  return copy;
}

std::shared_ptr<Observation3DRangeScan> Observation3DRangeScan::duplicateGetSmartPtr() const {
  return std::shared_ptr<Observation3DRangeScan>(clone());
}

}  // namespace rangemap
