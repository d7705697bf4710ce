#include "MrptObservations.h"

#include "MrptClasses.h"

#include <cmath>
#include <string>

namespace rangemap::io::detail {
namespace {

constexpr std::uint32_t kMaxRays = 1u << 24;

}  // namespace

std::shared_ptr<Observation2DRangeScan> readObservation2DPayload(MrptArchive& ar, const ObjectHeader& h) {
  if (h.version > 7) ar.failUnsupportedVersion(h);
  auto obs = std::make_shared<Observation2DRangeScan>();
  obs->aperture = ar.read<float>("aperture");
  obs->rightToLeft = ar.readBool("rightToLeft");
  obs->maxRange = ar.read<float>("maxRange");
  obs->sensorPose = readPose3D(ar);
  if (h.version < 6) readMatrix(ar, 36);  // the sensor pose's covariance, dropped in v6
  const std::uint64_t at = ar.offset();
  const auto n = ar.read<std::uint32_t>("scan size");
  if (n > kMaxRays) ar.fail("2D scan size " + std::to_string(n) + " is not plausible", at);
  ar.readArray(obs->scan, n, "ranges");
  if (h.version >= 1) {
    ar.readArray(obs->validRange, n, "validRange");
  } else {
    obs->validRange.resize(n);
    for (std::uint32_t i = 0; i < n; ++i) obs->validRange[i] = obs->scan[i] < obs->maxRange;
  }
  if (h.version >= 2) obs->stdError = ar.read<float>("stdError");
  if (h.version >= 3) obs->timestamp = ar.read<std::uint64_t>("timestamp");
  if (h.version >= 4) obs->beamAperture = ar.read<float>("beamAperture");
  if (h.version >= 5) {
    obs->sensorLabel = ar.readString("sensorLabel", 4096);
    obs->deltaPitch = ar.read<double>("deltaPitch");
  }
  if (h.version >= 7 && ar.readBool("hasIntensity")) ar.readArray(obs->intensity, n, "intensity");
  if (!std::isfinite(obs->aperture) || !std::isfinite(obs->maxRange)) ar.fail("2D scan: aperture or maxRange is not finite", h.offset);
  return obs;
}

std::optional<RawlogObservation> readMapObservation(MrptArchive& ar, const ObjectHeader& h, const std::string& images_dir) {
  std::optional<RawlogObservation> obs;
  if (h.bare == "CObservation3DRangeScan") {
    obs = readObservation3DPayload(ar, h, images_dir);
  } else if (h.bare == "CObservation2DRangeScan") {
    obs = readObservation2DPayload(ar, h);
  } else if (h.bare == "CObservationPointCloud") {
    obs = readPointCloudPayload(ar, h, images_dir);
  } else if (h.bare == "CObservationRotatingScan") {
    obs = readRotatingScanPayload(ar, h, images_dir);
  } else if (h.bare == "CObservationVelodyneScan") {
    obs = readVelodynePayload(ar, h);
  } else {
    return std::nullopt;
  }
  ar.readEndMarker(h);
  return obs;
}

}  // namespace rangemap::io::detail
