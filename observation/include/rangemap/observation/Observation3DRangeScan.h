#pragma once

#include <rangemap/core/Pose3D.h>
#include <rangemap/core/RGB8.h>
#include <rangemap/core/TCamera.h>
#include <rangemap/core/TPose3D.h>
#include <rangemap/core/Timestamp.h>
#include <rangemap/observation/PixelLabels.h>
#include <rangemap/observation/RangeImage.h>

#include <cstdint>
#include <memory>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace rangemap {

/// How the range image's values of an external file are encoded (see mrpt-reference §2.5).
enum class RangeFileEncoding : std::uint8_t {
  /// uint32 rows, uint32 cols, rows·cols uint16 × rangeUnits: MRPT ≥ 2.0 (observation v ≥ 9).
  units_uint16,
  /// a framed CMatrix of float metres: MRPT 1.x (observation v < 9).
  legacy_float_matrix,
};

/// Which sensor channel the intensity image comes from.
enum class IntensityChannel : std::int8_t { visible = 0, infrared = 1 };

/// Options of Observation3DRangeScan::project3DPointsFromDepthImage.
struct ProjectionOptions {
  /// Use the cached per-pixel look-up table (same results, faster).
  bool use_lut = true;
  /// Fill points3D_rgb from the intensity image (when there is one).
  bool compute_colour = false;
  /// With compute_colour: drop points that fall outside the intensity image instead of giving
  /// them white.
  bool only_points_with_colour = false;

  // MRPT 2.x's T3DPointsProjectionParams and TRangeImageFilterParams, with their semantics
  // (mrpt-reference §3.4); tested against MRPT 2.5.8's unprojectInto.
  /// d > 1: the image (W and H multiples of d) in d×d blocks, each giving one point at the
  /// block's smallest valid range along the ray of its centre pixel (r·d + d/2, c·d + d/2).
  int decimation = 1;
  /// One point per pixel (or block) in row-major order, (0,0,0) where there is none, instead
  /// of a compacted cloud.
  bool make_organized = false;
  /// Per-pixel range limits in metres, the range image's size; 0 means no limit there. Not
  /// owned: they must outlive the call. A range passes when it is ≥ the minimum and ≤ the
  /// maximum; where both limits are set, `range_check_between = false` keeps ranges outside.
  const RangeImage* range_mask_min = nullptr;
  const RangeImage* range_mask_max = nullptr;
  bool range_check_between = true;
  /// Writes 0 into the range image where a pixel fails the masks.
  bool mark_invalid_ranges = false;

  /// Whether a range D at pixel (r, c) is kept: D > 0 and within the masks (MRPT's
  /// TRangeImageFilter::do_range_filter).
  bool passesRangeMasks(Eigen::Index r, Eigen::Index c, float D) const;

  /// Whether only the compact fast path's options are set.
  bool isPlain() const {
    return decimation == 1 && !make_organized && range_mask_min == nullptr && range_mask_max == nullptr;
  }
};

/// A 3D range-image observation: depth and time-of-flight cameras, or any sensor that gives an
/// image of ranges and/or a cloud of 3D points. Modelled on MRPT's CObservation3DRangeScan,
/// with the same field and method names and semantics (mrpt-reference.md §2–§4), and with
/// MRPT's known defects fixed where noted.
///
/// Frames: points3D are in the observation (sensor) frame, +X forward along the optical axis,
/// +Y left, +Z up, metres. `sensorPose` is that frame on the robot; a point reaches a map as
/// robotPose ⊕ sensorPose ⊕ p. A point (0,0,0), NaN or inf is invalid.
///
/// Thread-safety: like a standard container. Concurrent const use of one observation is safe
/// except load(), which may fill externally stored fields; different observations are
/// independent (the projection LUT cache and the memory pool are shared safely).
class Observation3DRangeScan {
 public:
  Observation3DRangeScan();
  ~Observation3DRangeScan();
  /// Copies share the pixels of intensityImage and confidenceImage, as cv::Mat and MRPT 2.x's
  /// CImage copies do; clone() makes deep copies.
  Observation3DRangeScan(const Observation3DRangeScan&);
  Observation3DRangeScan(Observation3DRangeScan&&) noexcept;
  Observation3DRangeScan& operator=(const Observation3DRangeScan&);
  Observation3DRangeScan& operator=(Observation3DRangeScan&&) noexcept;

  // ---- 3D points -------------------------------------------------------------------------
  /// True when points3D_x/y/z hold data (possibly externally stored, see load()).
  bool hasPoints3D = false;
  std::vector<float> points3D_x, points3D_y, points3D_z;
  /// Pixel column and row of each point, as written by projection and by MRPT ≥ 1.5; the same
  /// length as points3D_x. Zero for points that did not come from a pixel.
  std::vector<std::uint16_t> points3D_idxs_x, points3D_idxs_y;
  /// Optional colour per point (empty, or one per point), filled by projection on request.
  std::vector<RGB8> points3D_rgb;
  /// Optional intensity per point (empty, or one per point), e.g. LiDAR reflectance.
  std::vector<float> points3D_intensity;
  /// rangemap's own, not MRPT's (never written to a rawlog): sensor-frame ends of rays that saw
  /// no return but whose path is taken as free space, as a planar laser's invalid rays are by
  /// MRPT's occupancy grids (Observation2DRangeScan::toRangeScan3D with NoReturnRays). Maps clear
  /// the space up to each end and mark nothing occupied; point maps ignore them.
  std::vector<Eigen::Vector3f> freeRayEnds;

  // ---- range image -----------------------------------------------------------------------
  bool hasRangeImage = false;
  /// Float metres, rangeImage(row, col). See range_is_depth for what a value measures.
  RangeImage rangeImage;
  /// true: values are depths along +X (Kinect-like); false: Euclidean distances from the
  /// optical centre (time-of-flight).
  bool range_is_depth = true;
  /// Metres per unit of integer range images in files (MRPT ≥ 2.0 stores uint16 × rangeUnits).
  float rangeUnits = 0.001f;
  /// Further range images of the same size (e.g. a multi-return sensor's "LAST" return), float
  /// metres like rangeImage; a rawlog stores them in rangeUnits. Never projected.
  std::map<std::string, RangeImage> rangeImageOtherLayers;

  // ---- intensity and confidence images ---------------------------------------------------
  bool hasIntensityImage = false;
  /// Grey (CV_8UC1, CV_16UC1) or colour (CV_8UC3 in OpenCV's BGR order, or CV_8UC4 BGRA).
  cv::Mat intensityImage;
  IntensityChannel intensityImageChannel = IntensityChannel::visible;
  bool hasConfidenceImage = false;
  /// CV_8UC1, 0 = lowest and 255 = highest confidence.
  cv::Mat confidenceImage;
  /// Semantic labels per pixel (MRPT's pixelLabels), when the observation has them.
  std::optional<PixelLabels> pixelLabels;
  bool hasPixelLabels() const { return pixelLabels.has_value(); }

  // ---- calibration and poses -------------------------------------------------------------
  /// Intrinsics of the depth camera (the one rangeImage is in).
  TCamera cameraParams;
  /// Intrinsics of the intensity camera.
  TCamera cameraParamsIntensity;
  /// Pose of the intensity camera's *optical* frame in the depth *sensor* frame. Default: the
  /// pure rotation (0,0,0, −90°, 0, −90°), i.e. the two cameras coincide.
  Pose3D relativePoseIntensityWRTDepth;
  /// Maximum range of the device in metres (metadata; projection does not filter by it).
  float maxRange = 5.0f;
  /// Pose of the observation frame on the robot.
  Pose3D sensorPose;
  /// 1-σ range noise of the device in metres, used by the integration's sensor model.
  float stdError = 0.01f;
  TTimeStamp timestamp = 0;
  std::string sensorLabel;

  // ---- projection ------------------------------------------------------------------------
  /// Computes points3D (and pixel indices) from rangeImage and cameraParams, compacted in
  /// row-major pixel order; pixels ≤ 0, NaN or inf are skipped. Formulas: see pixelDirection().
  /// Loads an externally stored range image first. Throws std::logic_error without a range
  /// image, std::invalid_argument for an unusable camera.
  void project3DPointsFromDepthImage(bool PROJ3D_USE_LUT = true);
  void project3DPointsFromDepthImage(const ProjectionOptions& options);

  /// Colours for the current points3D from the intensity image: the same pixel when the two
  /// cameras coincide, otherwise each point is moved into the intensity camera's optical frame
  /// (relativePoseIntensityWRTDepth⁻¹) and projected with cameraParamsIntensity, rounding to the
  /// nearest pixel. Points outside the image get white, or, with only_points_with_colour, are
  /// removed from points3D. Throws std::logic_error without an intensity image.
  void computePointColours(bool only_points_with_colour = false);

  /// Resizes points3D_x/y/z and the pixel indices (and colours, if present) together, taking
  /// buffers from a process-wide pool when the current ones are too small.
  void resizePoints3DVectors(std::size_t nPoints);

  /// An observation of n sensor-frame points that did not come from pixels (no range image, no
  /// pixel indices): what a LiDAR, a planar laser or a point cloud becomes for the maps. The
  /// points are left for the caller to fill.
  static Observation3DRangeScan ofSensorPoints(std::size_t n, const Pose3D& sensorPose, TTimeStamp timestamp,
                                               const std::string& sensorLabel, float maxRange);
  /// Like rangeImage.resize(H, W), but takes a same-sized buffer from the pool when it can.
  /// The contents are unspecified afterwards.
  void rangeImage_setSize(int HEIGHT, int WIDTH);

  // ---- external (delayed-load) storage ---------------------------------------------------
  bool points3D_isExternallyStored() const { return m_points3D_external_stored; }
  std::string points3D_getExternalStorageFile() const { return m_points3D_external_file; }
  void points3D_getExternalStorageFileAbsolutePath(std::string& out_path) const;
  std::string points3D_getExternalStorageFileAbsolutePath() const;
  /// Writes the points to use_this_base_dir/fileName (".txt": text, 3 rows × N; anything else:
  /// MRPT's gzip binary of three float vectors), marks them external and frees them from
  /// memory. The folder becomes this observation's external-storage base. Atomic; throws
  /// FileError if it cannot write.
  void points3D_convertToExternalStorage(const std::string& fileName,
                                         const std::string& use_this_base_dir);
  /// Marks the points as stored in `fileName` (relative to the base, or absolute) without
  /// writing anything, as a rawlog reader does.
  void points3D_setExternalStorage(const std::string& fileName);

  bool rangeImage_isExternallyStored() const { return m_rangeImage_external_stored; }
  std::string rangeImage_getExternalStorageFile() const { return m_rangeImage_external_file; }
  void rangeImage_getExternalStorageFileAbsolutePath(std::string& out_path) const;
  std::string rangeImage_getExternalStorageFileAbsolutePath() const;
  /// Writes the range image to use_this_base_dir/fileName in MRPT ≥ 2.0's layout (uint16 ×
  /// rangeUnits; ".txt" gives a text matrix of those integers), marks it external and frees it.
  /// Throws std::range_error if a range does not fit in uint16 units.
  void rangeImage_convertToExternalStorage(const std::string& fileName,
                                           const std::string& use_this_base_dir);
  /// Marks the range image as stored in `fileName` with the given encoding, as a reader does.
  void rangeImage_setExternalStorage(const std::string& fileName,
                                     RangeFileEncoding encoding = RangeFileEncoding::units_uint16);
  /// Clears the "externally stored" flag of the range image, and nothing else.
  void rangeImage_forceResetExternalStorage() { m_rangeImage_external_stored = false; }

  /// Marks the intensity (or confidence) image as a delayed-load image file (png, jpg, …), as a
  /// rawlog reader does for MRPT's external CImages; load() reads it, unload() frees it.
  void intensityImage_setExternalStorage(const std::string& fileName);
  void confidenceImage_setExternalStorage(const std::string& fileName);
  bool intensityImage_isExternallyStored() const { return !m_intensity_external_file.empty(); }
  bool confidenceImage_isExternallyStored() const { return !m_confidence_external_file.empty(); }
  std::string intensityImage_getExternalStorageFileAbsolutePath() const {
    return resolveExternalPath(m_intensity_external_file);
  }
  const std::string& intensityImage_getExternalStorageFile() const { return m_intensity_external_file; }
  const std::string& confidenceImage_getExternalStorageFile() const { return m_confidence_external_file; }

  /// The folder relative external file names are resolved against; empty means the
  /// process-wide base (getLazyLoadPathBase()).
  void setExternalStorageBaseDir(const std::string& dir) { m_external_base_dir = dir; }
  const std::string& externalStorageBaseDir() const { return m_external_base_dir; }

  /// Makes sure externally stored points, range image and images are in memory. No effect when nothing
  /// is external or it is already loaded. Throws FileError naming the file on a missing or
  /// corrupt file. Not thread-safe on the same observation.
  void load() const;
  /// Frees externally stored fields from memory (they stay external; load() brings them back).
  void unload();

  // ---- poses, cameras, copies ------------------------------------------------------------
  /// True when relativePoseIntensityWRTDepth is the pure rotation (0,0,0, −90°, 0, −90°): every
  /// translation component below 1e-7 and every rotation entry within 1e-7 of it.
  bool doDepthAndIntensityCamerasCoincide() const;

  void getSensorPose(Pose3D& out_sensorPose) const { out_sensorPose = sensorPose; }
  void getSensorPose(TPose3D& out_sensorPose) const { out_sensorPose = sensorPose.asTPose(); }
  void setSensorPose(const Pose3D& newSensorPose) { sensorPose = newSensorPose; }
  void setSensorPose(const TPose3D& newSensorPose) { sensorPose = Pose3D(newSensorPose); }

  /// Swaps every field with o (no copies).
  void swap(Observation3DRangeScan& o) noexcept;
  std::unique_ptr<Observation3DRangeScan> clone() const;
  std::shared_ptr<Observation3DRangeScan> duplicateGetSmartPtr() const;

  /// The half-open region of interest rows [r1, r2) × columns [c1, c2) as a new observation:
  /// the range, intensity and confidence images cropped, the points of those pixels (found
  /// through the pixel indices of a compacted cloud, or the position in an organised W·H cloud)
  /// with their pixel indices shifted, and cameraParams (and cameraParamsIntensity when the
  /// cameras coincide) with cx, cy shifted and ncols, nrows set to the region's size. Every
  /// other field is copied. Throws std::out_of_range unless r1 < r2 ≤ rows and c1 < c2 ≤ cols.
  void getZoneAsObs(Observation3DRangeScan& obs, const unsigned int& r1, const unsigned int& r2,
                    const unsigned int& c1, const unsigned int& c2) const;

  /// Recovers the depth camera's intrinsics (fx, fy, cx, cy, k1, k2, p1, p2) from an
  /// observation holding both a range image and the matching 3D cloud (organised W·H, or
  /// compacted with pixel indices) by Levenberg–Marquardt on the reprojection error of every
  /// 15th row and column. `camera_offset` (metres along +X) is added to the cloud first (1 cm for
  /// a SwissRanger). Uses the standard plumb-bob model of pixelDirection(), so the result
  /// round-trips through projection (MRPT's residual scales the tangential terms by x', y').
  /// Returns the mean reprojection error in pixels. Throws std::invalid_argument if there are
  /// too few usable points.
  static double recoverCameraCalibrationParameters(const Observation3DRangeScan& in_obs,
                                                   TCamera& out_camParams,
                                                   const double camera_offset = 0.01);

  /// Inserts this observation into a metric map: `map->insertObservation(*this, robotPose)` in
  /// MRPT's words. Defined by <rangemap/integration/...>, which must be included where this is
  /// instantiated; robotPose null means the identity. Returns whether the map changed.
  template <class METRICMAP>
  bool insertObservationInto(METRICMAP* theMap, const Pose3D* robotPose = nullptr) const {
    // Unqualified on purpose: found by argument-dependent lookup once the map type is known.
    return insertScanIntoMap(*this, *theMap, robotPose);
  }

 private:
  void projectWithMrptOptions(const ProjectionOptions& options);
  void releaseBuffersToPool() noexcept;
  bool pointsHaveColour() const { return !points3D_rgb.empty(); }
  std::string resolveExternalPath(const std::string& file) const;

  bool m_points3D_external_stored = false;
  std::string m_points3D_external_file;
  bool m_rangeImage_external_stored = false;
  std::string m_rangeImage_external_file;
  RangeFileEncoding m_rangeImage_external_encoding = RangeFileEncoding::units_uint16;
  std::string m_external_base_dir;
  std::string m_intensity_external_file, m_confidence_external_file;
  // Whether the externally stored fields are currently in memory.
  mutable bool m_points3D_loaded = true;
  mutable bool m_rangeImage_loaded = true;
};

inline void swap(Observation3DRangeScan& a, Observation3DRangeScan& b) noexcept { a.swap(b); }

}  // namespace rangemap
