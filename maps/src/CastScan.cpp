#include <rangemap/maps/CastScan.h>

#include "CastScanRays.h"

namespace rangemap {

CastScan::CastScan() : rays_(std::make_unique<Rays>()) {}
CastScan::~CastScan() = default;
CastScan::CastScan(CastScan&&) noexcept = default;
CastScan& CastScan::operator=(CastScan&&) noexcept = default;

const InsertStats& CastScan::stats() const {
  static const InsertStats none;
  return rays_ ? rays_->stats : none;
}

}  // namespace rangemap
