// libFuzzer target: any bytes given to the rawlog reader (3D, 2D and Velodyne scans, odometry) and to the
// simplemap reader end in observations, a clean stop or a FileError; never a crash, a hang or an
// unbounded allocation.
#include "FuzzInput.h"

#include <rangemap/files/FileError.h>
#include <rangemap/observation/io/RawlogReader.h>
#include <rangemap/observation/io/SimplemapReader.h>

namespace {

// Touch what a user would: projection of what was read must not crash either.
void use(const rangemap::io::RawlogObservation& observation) {
  if (const auto* scan2d = std::get_if<std::shared_ptr<rangemap::Observation2DRangeScan>>(&observation)) {
    (*scan2d)->toRangeScan3D();
    (*scan2d)->toRangeScan3D(rangemap::NoReturnRays{true, 0.0f});  // free rays from whatever maxRange it holds
    return;
  }
  if (const auto* rotating = std::get_if<std::shared_ptr<rangemap::ObservationRotatingScan>>(&observation)) {
    if ((*rotating)->canProject()) (*rotating)->toRangeScan3D();
    return;
  }
  if (const auto* velodyne = std::get_if<std::shared_ptr<rangemap::ObservationVelodyneScan>>(&observation)) {
    (*velodyne)->toRangeScan3D();  // the reader lets only 16, 32 or 64 lasers through
    return;
  }
  const auto& obs = std::get<std::shared_ptr<rangemap::Observation3DRangeScan>>(observation);
  if (obs->hasRangeImage && obs->cameraParams.isValid() && obs->rangeImage.size() < (1 << 20)) {
    try {
      obs->project3DPointsFromDepthImage();
    } catch (const std::invalid_argument&) {
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = rangemap::fuzz::writeInput(data, size);
  try {
    if (rangemap::io::isSimplemapFile(path)) {
      rangemap::io::SimplemapReader reader(path);
      while (auto keyframe = reader.next()) {
        for (const auto& obs : keyframe->observations) use(obs);
      }
    } else {
      rangemap::io::RawlogReader reader(path);
      while (auto entry = reader.nextEntry()) use(entry->observation);
    }
  } catch (const rangemap::FileError&) {
  }
  return 0;
}
