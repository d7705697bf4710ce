#include "MrptClasses.h"

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace rangemap::io::detail {
namespace {

constexpr std::uint32_t kMaxPoints = 1u << 26;

Pose3D poseFromMatrix(MrptArchive& ar, const Eigen::MatrixXd& m, std::uint64_t at) {
  if (m.rows() != 4 || m.cols() != 4) ar.fail("CPose3D: expected a 4x4 matrix", at);
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  try {
    return Pose3D::FromQuaternion(m.topRightCorner<3, 1>(), Eigen::Quaterniond(R));
  } catch (const std::invalid_argument& e) {
    ar.fail(std::string("CPose3D: ") + e.what(), at);
  }
}

}  // namespace

Eigen::MatrixXd readMatrix(MrptArchive& ar, std::uint32_t max_elements) {
  const ObjectHeader h = ar.expectHeader({"CMatrixF", "CMatrixD"}, "a CMatrix");
  if (h.version != 0) ar.failUnsupportedVersion(h);
  const auto rows = ar.read<std::uint32_t>("matrix rows"), cols = ar.read<std::uint32_t>("matrix cols");
  if (std::uint64_t(rows) * cols > max_elements) {
    ar.fail(h.name + ": " + std::to_string(rows) + "x" + std::to_string(cols) + " is not plausible here", h.offset);
  }
  Eigen::MatrixXd m(rows, cols);
  if (h.bare == "CMatrixD") {
    std::vector<double> v;
    ar.readArray(v, std::uint64_t(rows) * cols, "matrix elements");
    m = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(v.data(), rows, cols);
  } else {
    std::vector<float> v;
    ar.readArray(v, std::uint64_t(rows) * cols, "matrix elements");
    m = Eigen::Map<Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(v.data(), rows, cols).cast<double>();
  }
  ar.readEndMarker(h);
  return m;
}

Pose3D readPose3D(MrptArchive& ar) {
  const ObjectHeader h = ar.expectHeader({"CPose3D"}, "a CPose3D");
  Pose3D pose;
  switch (h.version) {
    case 0:
    case 1:
      pose = poseFromMatrix(ar, readMatrix(ar, 16), h.offset);
      break;
    case 2: {
      double v[7];
      for (double& x : v) x = ar.read<double>("CPose3D v2");
      try {
        pose = Pose3D::FromQuaternion(v[0], v[1], v[2], v[3], v[4], v[5], v[6]);
      } catch (const std::invalid_argument& e) {
        ar.fail(std::string("CPose3D: ") + e.what(), h.offset);
      }
      break;
    }
    case 3: {
      double v[12];
      for (double& x : v) x = ar.read<double>("CPose3D v3");
      Eigen::Matrix3d R;
      R << v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11];
      try {
        // A rotation within 1e-6 is kept as stored, as MRPT does, so that it is written back
        // bit for bit. Coarser ones (float-printed matrices of older tools) are re-orthonormalised;
        // a bit flip in a rotation entry is still rejected below.
        pose = Pose3D::FromTranslationAndRowMajorRotation(v);
        break;
      } catch (const std::invalid_argument&) {
      }
      try {
        pose = Pose3D::FromQuaternion(Eigen::Vector3d(v[0], v[1], v[2]), Eigen::Quaterniond(R));
        if ((pose.rotation() - R).cwiseAbs().maxCoeff() > 1e-4) throw std::invalid_argument("the matrix is not a rotation");
      } catch (const std::invalid_argument& e) {
        ar.fail(std::string("CPose3D: ") + e.what(), h.offset);
      }
      break;
    }
    default:
      ar.fail("CPose3D: unsupported version " + std::to_string(h.version), h.offset);
  }
  ar.readEndMarker(h);
  return pose;
}

TCamera readTCamera(MrptArchive& ar) {
  const ObjectHeader h = ar.expectHeader({"TCamera"}, "a TCamera");
  if (h.version > 6) ar.fail("TCamera: unsupported version " + std::to_string(h.version), h.offset);
  TCamera cam;
  cam.focalLengthMeters = ar.read<double>("focalLengthMeters");
  const int n_dist = h.version >= 3 ? 8 : 5;
  for (int i = 0; i < n_dist; ++i) cam.dist[std::size_t(i)] = ar.read<double>("distortion");
  if (h.version >= 4) {
    cam.fx = ar.read<double>("fx"), cam.fy = ar.read<double>("fy");
    cam.cx = ar.read<double>("cx"), cam.cy = ar.read<double>("cy");
  } else {
    const Eigen::MatrixXd K = readMatrix(ar, 9);
    if (K.rows() != 3 || K.cols() != 3) ar.fail("TCamera: the intrinsic matrix is not 3x3", h.offset);
    cam.fx = K(0, 0), cam.fy = K(1, 1), cam.cx = K(0, 2), cam.cy = K(1, 2);
    if (h.version == 0) readMatrix(ar, 5);  // an old 1x5 distortion copy, discarded
  }
  if (h.version >= 2) {
    cam.nrows = ar.read<std::uint32_t>("nrows");
    cam.ncols = ar.read<std::uint32_t>("ncols");
  }
  if (h.version >= 5) cam.cameraName = ar.readString("cameraName", 4096);
  cam.distortion = DistortionModel::plumb_bob;
  if (h.version >= 6) {
    const auto model = ar.read<std::uint8_t>("distortion model");
    if (model > 2) ar.fail("TCamera: unknown distortion model " + std::to_string(model), h.offset);
    cam.distortion = static_cast<DistortionModel>(model);
  }
  ar.readEndMarker(h);
  return cam;
}

namespace {

void readPoints(MrptArchive& ar, const ObjectHeader& h, Observation3DRangeScan& obs) {
  const std::uint64_t at = ar.offset();
  const auto n = ar.read<std::uint32_t>("point count");
  if (n > kMaxPoints) ar.fail("point count " + std::to_string(n) + " is not plausible", at);
  ar.readArray(obs.points3D_x, n, "points3D_x");
  ar.readArray(obs.points3D_y, n, "points3D_y");
  ar.readArray(obs.points3D_z, n, "points3D_z");
  if (h.version == 0) ar.skipBytes(n, "validRange");
  if (h.version >= 8) {
    ar.readArray(obs.points3D_idxs_x, n, "points3D_idxs_x");
    ar.readArray(obs.points3D_idxs_y, n, "points3D_idxs_y");
  }
}

void readRangeImage(MrptArchive& ar, const ObjectHeader& h, Observation3DRangeScan& obs) {
  if (h.version < 9) {
    const Eigen::MatrixXd m = readMatrix(ar, std::uint32_t(kMaxImageSide) * 4096);
    obs.rangeImage = m.cast<float>();
    return;
  }
  const std::uint64_t at = ar.offset();
  const auto rows = ar.read<std::uint32_t>("range rows"), cols = ar.read<std::uint32_t>("range cols");
  checkSide(ar, rows, "range image rows", at);
  checkSide(ar, cols, "range image cols", at);
  std::vector<std::uint16_t> v;
  ar.readArray(v, std::uint64_t(rows) * cols, "range values");
  obs.rangeImage.resize(rows, cols);
  const double units = decimalRangeUnits(obs.rangeUnits);
  for (std::size_t i = 0; i < v.size(); ++i) obs.rangeImage.data()[i] = static_cast<float>(v[i] * units);
}

void attachImage(const MrptImage& img, cv::Mat& target, bool intensity, Observation3DRangeScan& obs) {
  if (img.external_file.empty()) {
    target = img.pixels;
  } else if (intensity) {
    obs.intensityImage_setExternalStorage(img.external_file);
  } else {
    obs.confidenceImage_setExternalStorage(img.external_file);
  }
}

constexpr std::uint64_t kMaxLabelPixels = std::uint64_t{1} << 26;

/// The stored width of one pixel's bit field for MRPT's BITFIELD_BYTES (its reader maps 3 to 4
/// and 5–8 to 8).
unsigned storedLabelBytes(unsigned bitfield_bytes) { return bitfield_bytes <= 2 ? bitfield_bytes : bitfield_bytes <= 4 ? 4 : 8; }

/// The pixel-label block (block v1): bit fields stored column-major, then the label names.
PixelLabels readPixelLabels(MrptArchive& ar, std::uint64_t at) {
  const auto block_version = ar.read<std::uint8_t>("pixel labels version");
  if (block_version != 1) ar.fail("pixel labels: unsupported block version " + std::to_string(block_version), at);
  const auto declared = ar.read<std::uint8_t>("pixel label bytes");
  if (declared < 1 || declared > 8) ar.fail("pixel labels: bad bit-field width " + std::to_string(declared), at);
  const unsigned width = storedLabelBytes(declared);
  const auto rows = ar.read<std::uint32_t>("label rows"), cols = ar.read<std::uint32_t>("label cols");
  checkSide(ar, rows, "label rows", at);
  checkSide(ar, cols, "label cols", at);
  // Eight bytes a pixel in memory: bounded before the allocation, not after the read.
  if (std::uint64_t(rows) * cols > kMaxLabelPixels) ar.fail("pixel labels: " + std::to_string(rows) + "x" + std::to_string(cols) + " is not plausible", at);
  PixelLabels labels(static_cast<std::uint8_t>(width));
  labels.setSize(rows, cols);
  std::vector<std::uint8_t> column(std::size_t(rows) * width);
  for (std::uint32_t c = 0; c < cols; ++c) {
    ar.readBytes(column.data(), column.size(), "pixel labels");
    for (std::uint32_t r = 0; r < rows; ++r) {
      std::uint64_t v = 0;
      for (unsigned k = 0; k < width; ++k) v |= std::uint64_t(column[r * width + k]) << (8 * k);
      labels.bits(r, c) = v;
    }
  }
  // std::map<uint32, std::string> of label names.
  ar.readString("map tag", 64);
  ar.readString("key type", 64);
  ar.readString("value type", 64);
  const auto n = ar.read<std::uint32_t>("label count");
  if (n > (1u << 16)) ar.fail("pixel labels: label count is not plausible", at);
  for (std::uint32_t i = 0; i < n; ++i) {
    const auto id = ar.read<std::uint32_t>("label id");
    labels.names[id] = ar.readString("label name", 4096);
  }
  return labels;
}

/// The extra range layers (v10), in metres. Writers store (cols, rows) and MRPT reads them back
/// as (rows, cols), so the main image's size is taken when the product matches; without an
/// embedded main image (an external one) the writers' order is taken.
void readLayers(MrptArchive& ar, Observation3DRangeScan& obs, std::uint64_t at) {
  const auto layers = ar.read<std::uint8_t>("range layer count");
  for (unsigned i = 0; i < layers; ++i) {
    std::string name = ar.readString("layer name", 4096);
    const auto a = ar.read<std::uint32_t>("layer dimension"), b = ar.read<std::uint32_t>("layer dimension");
    checkSide(ar, a, "layer dimension", at);
    checkSide(ar, b, "layer dimension", at);
    const bool main_size = obs.rangeImage.size() > 0;
    if (main_size && std::uint64_t(a) * b != std::uint64_t(obs.rangeImage.size())) {
      ar.fail("range layer '" + name + "' of " + std::to_string(a) + "x" + std::to_string(b) +
                  " does not match the range image", at);
    }
    const Eigen::Index rows = main_size ? obs.rangeImage.rows() : Eigen::Index(b);
    const Eigen::Index cols = main_size ? obs.rangeImage.cols() : Eigen::Index(a);
    std::vector<std::uint16_t> units;
    ar.readArray(units, std::uint64_t(a) * b, "range layer values");
    RangeImage layer(rows, cols);
    const double scale = decimalRangeUnits(obs.rangeUnits);
    for (Eigen::Index k = 0; k < layer.size(); ++k) layer.data()[k] = static_cast<float>(units[std::size_t(k)] * scale);
    obs.rangeImageOtherLayers[std::move(name)] = std::move(layer);
  }
}

}  // namespace

std::shared_ptr<Observation3DRangeScan> readObservation3DPayload(MrptArchive& ar, const ObjectHeader& h,
                                                                 const std::string& images_dir) {
  if (h.version > 10) ar.fail("CObservation3DRangeScan: unsupported version " + std::to_string(h.version), h.offset);
  auto obs = std::make_shared<Observation3DRangeScan>();
  obs->setExternalStorageBaseDir(images_dir);
  obs->maxRange = ar.read<float>("maxRange");
  obs->sensorPose = readPose3D(ar);
  obs->hasPoints3D = h.version >= 1 ? ar.readBool("hasPoints3D") : true;
  if (obs->hasPoints3D) readPoints(ar, h, *obs);
  if (h.version >= 1) {
    obs->hasRangeImage = ar.readBool("hasRangeImage");
    if (h.version >= 9) obs->rangeUnits = ar.read<float>("rangeUnits");
    if (!(obs->rangeUnits > 0 && std::isfinite(obs->rangeUnits))) ar.fail("rangeUnits must be > 0", h.offset);
    if (obs->hasRangeImage) readRangeImage(ar, h, *obs);
    obs->hasIntensityImage = ar.readBool("hasIntensityImage");
    if (obs->hasIntensityImage) attachImage(readImage(ar), obs->intensityImage, true, *obs);
    obs->hasConfidenceImage = ar.readBool("hasConfidenceImage");
    if (obs->hasConfidenceImage) attachImage(readImage(ar), obs->confidenceImage, false, *obs);
  }
  if (h.version >= 2) obs->cameraParams = readTCamera(ar);
  if (h.version >= 4) {
    obs->cameraParamsIntensity = readTCamera(ar);
    obs->relativePoseIntensityWRTDepth = readPose3D(ar);
  } else {
    // Before v4 the intensity camera is the depth camera and the relative pose the identity
    // (not the "cameras coincide" rotation).
    obs->cameraParamsIntensity = obs->cameraParams;
    obs->relativePoseIntensityWRTDepth = Pose3D();
  }
  obs->stdError = ar.read<float>("stdError");
  obs->timestamp = ar.read<std::uint64_t>("timestamp");
  obs->sensorLabel = ar.readString("sensorLabel", 4096);
  if (h.version >= 3) {
    const bool points_external = ar.readBool("points3D external flag");
    const std::string points_file = ar.readString("points3D external file", 4096);
    const bool range_external = ar.readBool("rangeImage external flag");
    const std::string range_file = ar.readString("rangeImage external file", 4096);
    if (points_external) obs->points3D_setExternalStorage(points_file);
    if (range_external) {
      obs->rangeImage_setExternalStorage(range_file, h.version < 9 ? RangeFileEncoding::legacy_float_matrix
                                                                   : RangeFileEncoding::units_uint16);
      // The old rgbd_dataset2rawlog tool wrote 640x480 cameras with ncols and nrows swapped.
      if (h.version < 9 && obs->cameraParams.ncols == 480 && obs->cameraParams.nrows == 640) {
        std::swap(obs->cameraParams.ncols, obs->cameraParams.nrows);
      }
    }
  }
  obs->range_is_depth = h.version >= 5 ? ar.readBool("range_is_depth") : true;
  if (h.version >= 6) {
    const auto channel = ar.read<std::int8_t>("intensityImageChannel");
    obs->intensityImageChannel = channel == 1 ? IntensityChannel::infrared : IntensityChannel::visible;
  }
  if (h.version >= 7 && ar.readBool("hasPixelLabels")) obs->pixelLabels = readPixelLabels(ar, h.offset);
  if (h.version >= 10) readLayers(ar, *obs, h.offset);
  // MRPT fixes a camera whose size disagrees with the range image to the image's size.
  if (obs->hasRangeImage && !obs->rangeImage_isExternallyStored() &&
      (obs->cameraParams.ncols != obs->rangeImage.cols() || obs->cameraParams.nrows != obs->rangeImage.rows())) {
    obs->cameraParams.ncols = static_cast<std::uint32_t>(obs->rangeImage.cols());
    obs->cameraParams.nrows = static_cast<std::uint32_t>(obs->rangeImage.rows());
  }
  return obs;
}

}  // namespace rangemap::io::detail
