#include "MrptPosePdf.h"

#include "MrptClasses.h"

#include <cmath>
#include <limits>
#include <string>

#include <Eigen/SVD>

namespace rangemap::io::detail {
namespace {

constexpr std::uint32_t kMaxParticles = 1u << 24;

/// Pose3D refuses non-finite values with std::invalid_argument; in a file that is a FileError.
template <class MakePose>
Pose3D checkedPose(MrptArchive& ar, std::uint64_t at, const char* what, MakePose&& make) {
  try {
    return make();
  } catch (const std::invalid_argument& e) {
    ar.fail(std::string(what) + ": " + e.what(), at);
  }
}

Pose3D planarPose(MrptArchive& ar, std::uint64_t at, double x, double y, double phi) {
  return checkedPose(ar, at, "planar pose", [&] { return Pose3D(x, y, 0.0, phi, 0.0, 0.0); });
}

/// MRPT's weighted SE(3) mean of particles or modes, w_i = exp(log_w_i): translations averaged,
/// rotations by the chordal mean (the rotation nearest Σ w_i R_i), which for planar poses is
/// atan2(Σ w sin φ, Σ w cos φ). Streamed, and rescaled to the largest log-weight seen so far
/// so that no weight underflows (MRPT does not rescale; the mean is the same).
class WeightedPoseMean {
 public:
  void add(double log_w, const Pose3D& p) {
    if (!std::isfinite(log_w)) return;
    if (log_w > max_log_w_) {
      const double scale = std::exp(max_log_w_ - log_w);
      t_ *= scale;
      R_ *= scale;
      w_ *= scale;
      max_log_w_ = log_w;
    }
    const double w = std::exp(log_w - max_log_w_);
    t_ += w * p.translation();
    R_ += w * p.rotation();
    w_ += w;
  }
  Pose3D mean(MrptArchive& ar, std::uint64_t at) const {
    if (!(w_ > 0)) ar.fail("pose PDF: no particle or mode has a finite weight", at);
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R_, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
    return checkedPose(ar, at, "pose PDF mean", [&] { return Pose3D(t_ / w_, svd.matrixU() * D * svd.matrixV().transpose()); });
  }

 private:
  double max_log_w_ = -std::numeric_limits<double>::infinity();
  double w_ = 0.0;
  Eigen::Vector3d t_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_ = Eigen::Matrix3d::Zero();
};

std::uint32_t particleCount(MrptArchive& ar, const ObjectHeader& h) {
  const std::uint64_t at = ar.offset();
  const auto n = ar.read<std::uint32_t>("particle count");
  if (n > kMaxParticles) ar.fail(h.name + ": " + std::to_string(n) + " particles is not plausible", at);
  return n;
}

Pose3D readTPose2D(MrptArchive& ar) {
  const std::uint64_t at = ar.offset();
  const double x = ar.read<double>("x"), y = ar.read<double>("y"), phi = ar.read<double>("phi");
  return planarPose(ar, at, x, y, phi);
}

Pose3D readTPose3D(MrptArchive& ar) {
  const std::uint64_t at = ar.offset();
  double v[6];
  for (double& x : v) x = ar.read<double>("TPose3D");
  return checkedPose(ar, at, "TPose3D", [&] { return Pose3D(v[0], v[1], v[2], v[3], v[4], v[5]); });
}

/// CPose3DPDFGaussian v1 / GaussianInf v0: the mean, then 21 packed covariance entries.
Pose3D readGaussian3D(MrptArchive& ar, const ObjectHeader& h) {
  if (h.version != (h.bare == "CPose3DPDFGaussian" ? 1 : 0)) ar.failUnsupportedVersion(h);
  const Pose3D mean = readPose3D(ar);
  ar.skipBytes(21 * 8, "6x6 covariance");
  return mean;
}

/// CPose3DPDFParticles / CPosePDFParticles v0 (framed poses) or v1 (TPose2D/3D values).
template <class ReadFramed, class ReadValue>
Pose3D readParticles(MrptArchive& ar, const ObjectHeader& h, ReadFramed&& framed, ReadValue&& value) {
  if (h.version > 1) ar.failUnsupportedVersion(h);
  WeightedPoseMean mean;
  const std::uint32_t n = particleCount(ar, h);
  for (std::uint32_t i = 0; i < n; ++i) {
    const double log_w = ar.read<double>("particle log-weight");
    mean.add(log_w, h.version == 0 ? framed(ar) : value(ar));
  }
  return mean.mean(ar, h.offset);
}

/// A sum of Gaussians: each mode's weight (linear in v0, log in later versions), its mean, and
/// its covariance, stepped over by `skip_covariance`.
template <class ReadMode, class SkipCovariance>
Pose3D readSog(MrptArchive& ar, const ObjectHeader& h, ReadMode&& read_mode, SkipCovariance&& skip_covariance) {
  WeightedPoseMean mean;
  const std::uint32_t n = particleCount(ar, h);
  for (std::uint32_t i = 0; i < n; ++i) {
    const double w = ar.read<double>("mode weight");
    const Pose3D mode = read_mode(ar);
    skip_covariance(ar);
    mean.add(h.version == 0 ? std::log(std::max(w, 1e-300)) : w, mode);
  }
  return mean.mean(ar, h.offset);
}

/// CPose3DPDFSOG v0 (linear weights) or v2 (log-weights); each mode has a 6×6 CMatrixD.
Pose3D readSog3D(MrptArchive& ar, const ObjectHeader& h) {
  if (h.version != 0 && h.version != 2) ar.failUnsupportedVersion(h);
  return readSog(ar, h, [](MrptArchive& a) { return readPose3D(a); }, [](MrptArchive& a) { readMatrix(a, 36); });
}

/// CPosePDFGaussian v0 (a 3×3 CMatrixF), v1 (6 packed floats), v2 (6 packed doubles).
Pose3D readGaussian2D(MrptArchive& ar, const ObjectHeader& h) {
  if (h.version > 2) ar.failUnsupportedVersion(h);
  const Pose3D mean = readPose2D(ar);
  if (h.version == 0) {
    readMatrix(ar, 9);
  } else {
    ar.skipBytes(h.version == 1 ? 6 * 4 : 6 * 8, "3x3 covariance");
  }
  return mean;
}

Pose3D readGaussianInf2D(MrptArchive& ar, const ObjectHeader& h) {
  if (h.version != 0) ar.failUnsupportedVersion(h);
  const Pose3D mean = readTPose2D(ar);
  ar.skipBytes(6 * 8, "3x3 information matrix");
  return mean;
}

/// CPosePDFSOG v0–v2: linear weights in v0; the packed covariance is float in v1 only.
Pose3D readSog2D(MrptArchive& ar, const ObjectHeader& h) {
  if (h.version > 2) ar.failUnsupportedVersion(h);
  const std::uint64_t covariance_bytes = h.version == 1 ? 6 * 4 : 6 * 8;
  return readSog(ar, h, [](MrptArchive& a) { return readPose2D(a); },
                 [&](MrptArchive& a) { a.skipBytes(covariance_bytes, "3x3 covariance"); });
}

Pose3D readPosePdfPayload(MrptArchive& ar, const ObjectHeader& h) {
  if (h.bare == "CPose3DPDFGaussian" || h.bare == "CPose3DPDFGaussianInf") return readGaussian3D(ar, h);
  if (h.bare == "CPose3DPDFParticles") {
    return readParticles(ar, h, [](MrptArchive& a) { return readPose3D(a); }, [](MrptArchive& a) { return readTPose3D(a); });
  }
  if (h.bare == "CPose3DPDFSOG") return readSog3D(ar, h);
  if (h.bare == "CPosePDFGaussian") return readGaussian2D(ar, h);
  if (h.bare == "CPosePDFGaussianInf") return readGaussianInf2D(ar, h);
  if (h.bare == "CPosePDFParticles") {
    return readParticles(ar, h, [](MrptArchive& a) { return readPose2D(a); }, [](MrptArchive& a) { return readTPose2D(a); });
  }
  if (h.bare == "CPosePDFSOG") return readSog2D(ar, h);
  ar.fail("'" + h.name + "' is not a pose PDF class this reader knows (a CPosePDFGrid cannot be read)", h.offset);
}

}  // namespace

Pose3D readPose2D(MrptArchive& ar) {
  const ObjectHeader h = ar.expectHeader({"CPose2D"}, "a CPose2D");
  if (h.version > 1) ar.failUnsupportedVersion(h);
  Pose3D p;
  if (h.version == 0) {
    const float x = ar.read<float>("x"), y = ar.read<float>("y"), phi = ar.read<float>("phi");
    p = planarPose(ar, h.offset, x, y, phi);
  } else {
    p = readTPose2D(ar);
  }
  ar.readEndMarker(h);
  return p;
}

Pose3D readPosePdfMean(MrptArchive& ar) {
  const ObjectHeader h = ar.readHeader("a pose PDF");
  const Pose3D mean = readPosePdfPayload(ar, h);
  ar.readEndMarker(h);
  return mean;
}

}  // namespace rangemap::io::detail
