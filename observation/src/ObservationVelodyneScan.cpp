#include <rangemap/observation/ObservationVelodyneScan.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace rangemap {
namespace {

constexpr int kBlocks = 12, kSlots = 32, kBlockBytes = 100, kRotationUnits = 36000;
constexpr std::uint16_t kUpperBank = 0xEEFF, kLowerBank = 0xDDFF;
constexpr std::uint8_t kDualReturn = 0x39;

enum class VelodyneModel { vlp16, hdl32, hdl64 };

VelodyneModel modelOf(std::size_t lasers) {
  switch (lasers) {
    case 16: return VelodyneModel::vlp16;
    case 32: return VelodyneModel::hdl32;
    case 64: return VelodyneModel::hdl64;
    default:
      throw std::invalid_argument("ObservationVelodyneScan: " + std::to_string(lasers) +
                                  " calibration records; VLP-16, HDL-32 and HDL-64 have 16, 32 and 64");
  }
}

std::uint16_t u16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }

/// v mod 36000 in [0, 36000), also for the out-of-range azimuths of a damaged packet.
int wrapRotation(long v) {
  v %= kRotationUnits;
  return static_cast<int>(v < 0 ? v + kRotationUnits : v);
}

/// MRPT's bearing table: θ_i = −π + i·2π/35999 accumulated in double, cos and sin as floats.
struct BearingTable {
  std::vector<float> cos_theta, sin_theta;
  BearingTable() : cos_theta(kRotationUnits), sin_theta(kRotationUnits) {
    const double step = 2.0 * std::numbers::pi / (kRotationUnits - 1);
    double theta = -std::numbers::pi;
    for (int i = 0; i < kRotationUnits; ++i, theta += step) {
      cos_theta[i] = static_cast<float>(std::cos(theta));
      sin_theta[i] = static_cast<float>(std::sin(theta));
    }
  }
};

const BearingTable& bearingTable() {
  static const BearingTable table;
  return table;
}

/// MRPT's azimuth step of a packet: the 7th smallest of the block-to-block differences.
int medianAzimuthStep(const std::uint8_t* packet, bool dual) {
  const int stride = dual ? 2 : 1;
  // 11 differences, or 10 in dual mode: the unused slot sorts last.
  std::array<int, kBlocks - 1> steps;
  steps.fill(std::numeric_limits<int>::max());
  for (int b = 0; b + stride < kBlocks; ++b) {
    const int a0 = u16(packet + b * kBlockBytes + 2), a1 = u16(packet + (b + stride) * kBlockBytes + 2);
    steps[std::size_t(b)] = wrapRotation(long{a1} - a0);
  }
  std::sort(steps.begin(), steps.end());
  return steps[6];
}

/// When in the block a laser fired, as f32 sums in MRPT's order: τ and the block's start and
/// end τ0, τ1 (µs). HDL-64 has no interpolation (τ1 − τ0 = 1, τ = τ0).
struct FiringTime {
  float tau = 0, tau0 = 0, tau1 = 1;
};

FiringTime firingTime(VelodyneModel model, int block, int slot, int laser, bool dual) {
  FiringTime t;
  if (model == VelodyneModel::vlp16) {
    const float beta = static_cast<float>(dual ? block / 2 : block);
    t.tau0 = beta * 110.592f;
    t.tau1 = (beta + 1.0f) * 110.592f;
    t.tau = beta * 110.592f + static_cast<float>(laser) * 2.304f;
    if (slot >= 16) t.tau += 55.296f;  // the block's second firing sequence
  } else if (model == VelodyneModel::hdl32) {
    t.tau0 = static_cast<float>(block) * 46.08f;
    t.tau1 = static_cast<float>(block + 1) * 46.08f;
    t.tau = static_cast<float>(block) * 46.08f + static_cast<float>(slot) * 1.152f;
  }
  return t;
}

struct AzimuthWindow {
  int lo, hi;
  bool contains(int a) const { return lo <= hi ? a >= lo && a <= hi : a >= lo || a <= hi; }
};

/// Everything the per-return work needs that is the same for a whole scan.
struct ScanGeometry {
  VelodyneModel model;
  const std::vector<VelodyneLaserCalibration>& calibration;
  const VelodynePointCloudOptions& options;
  float min_distance, max_distance;
  AzimuthWindow window;
};

void addReturn(const ScanGeometry& g, int laser, float d, int azimuth, std::uint8_t reflectivity, VelodynePoints& out) {
  const VelodyneLaserCalibration& c = g.calibration[laser];
  const float cos_v = static_cast<float>(c.cosVertCorrection), sin_v = static_cast<float>(c.sinVertCorrection);
  const float h_offset = static_cast<float>(c.horizontalOffsetCorrection);
  const float v_offset = static_cast<float>(c.verticalOffsetCorrection);
  float xy = d * cos_v;
  if (v_offset != 0.0f) xy += v_offset * sin_v;
  const int index = (azimuth + kRotationUnits / 2) % kRotationUnits;
  const float cos_t = bearingTable().cos_theta[index], sin_t = bearingTable().sin_theta[index];
  out.x.push_back(xy * cos_t + h_offset * sin_t);
  out.y.push_back(-(xy * sin_t - h_offset * cos_t));
  out.z.push_back(d * sin_v + v_offset);
  out.intensity.push_back(reflectivity);
  out.laser_id.push_back(static_cast<std::int16_t>(laser));
}

void addBlock(const ScanGeometry& g, const std::uint8_t* packet, int b, int azimuth_step, bool dual, VelodynePoints& out) {
  const std::uint8_t* block = packet + b * kBlockBytes;
  const std::uint16_t header = u16(block);
  if (header != kUpperBank && !(g.model == VelodyneModel::hdl64 && header == kLowerBank)) return;
  const int bank = header == kLowerBank ? 32 : 0;
  const int azimuth = u16(block + 2);
  const int slots = g.options.every_return ? kSlots : 16;
  for (int k = 0; k < slots; ++k) {
    const std::uint16_t raw = u16(block + 4 + 3 * k);
    if (raw == 0) continue;
    if (dual && b % 2 == 1 && (raw == u16(block - kBlockBytes + 4 + 3 * k) || !g.options.dualKeepStrongest)) continue;
    if (dual && b % 2 == 0 && !g.options.dualKeepLast) continue;
    const int laser = g.model == VelodyneModel::vlp16 ? k % 16 : k + bank;
    if (laser >= static_cast<int>(g.calibration.size())) continue;
    const float d = static_cast<float>(raw) * 0.002f + static_cast<float>(g.calibration[laser].distanceCorrection);  // f32, as MRPT
    if (d < g.min_distance || d > g.max_distance) continue;
    const FiringTime t = firingTime(g.model, b, k, laser, dual);
    // The times are f32 sums, the interpolation is in double, rounded half to even: MRPT's
    // arithmetic, which the test against MRPT's VLP-16 sample holds bit for bit.
    const double shift = std::nearbyint(double(azimuth_step) * double(t.tau - t.tau0) / double(t.tau1 - t.tau0));
    const int a = wrapRotation(std::lrint(static_cast<float>(azimuth) + static_cast<float>(shift)));
    if (!g.window.contains(a)) continue;
    addReturn(g, laser, d, a, block[4 + 3 * k + 2], out);
  }
}

}  // namespace

VelodynePoints ObservationVelodyneScan::generatePointCloud(const VelodynePointCloudOptions& options) const {
  if (scan_packets.empty()) return {};
  const ScanGeometry g{modelOf(calibration.size()),
                       calibration,
                       options,
                       std::max(static_cast<float>(minRange), options.minDistance),
                       std::min(static_cast<float>(maxRange), options.maxDistance),
                       {static_cast<int>(std::lround(100.0 * options.minAzimuth_deg)),
                        static_cast<int>(std::lround(100.0 * options.maxAzimuth_deg))}};
  VelodynePoints out;
  for (const VelodyneRawPacket& p : scan_packets) {
    const bool dual = p.bytes[1204] == kDualReturn;
    const int step = medianAzimuthStep(p.bytes.data(), dual);
    for (int b = 0; b < kBlocks; ++b) addBlock(g, p.bytes.data(), b, step, dual, out);
  }
  return out;
}

Observation3DRangeScan ObservationVelodyneScan::toRangeScan3D(const VelodynePointCloudOptions& options) const {
  const VelodynePoints points = point_cloud.size() > 0 ? point_cloud : generatePointCloud(options);
  Observation3DRangeScan out =
      Observation3DRangeScan::ofSensorPoints(points.size(), sensorPose, timestamp, sensorLabel, static_cast<float>(maxRange));
  std::copy(points.x.begin(), points.x.end(), out.points3D_x.begin());
  std::copy(points.y.begin(), points.y.end(), out.points3D_y.begin());
  std::copy(points.z.begin(), points.z.end(), out.points3D_z.begin());
  if (points.intensity.size() == points.size()) out.points3D_intensity.assign(points.intensity.begin(), points.intensity.end());
  return out;
}

}  // namespace rangemap
