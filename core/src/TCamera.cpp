#include <rangemap/core/TCamera.h>

#include <algorithm>
#include <cmath>

namespace rangemap {

bool TCamera::isValid() const {
  const bool finite = std::isfinite(fx) && std::isfinite(fy) && std::isfinite(cx) &&
                      std::isfinite(cy) &&
                      std::all_of(dist.begin(), dist.end(), [](double d) { return std::isfinite(d); });
  // A negative focal length is an image axis pointing the other way, which the same formulas
  // handle; only zero cannot project.
  return finite && fx != 0 && fy != 0;
}

bool TCamera::hasDistortion() const {
  return distortion == DistortionModel::plumb_bob &&
         std::any_of(dist.begin(), dist.end(), [](double d) { return d != 0.0; });
}

Eigen::Matrix3d TCamera::intrinsicMatrix() const {
  Eigen::Matrix3d K;
  K << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return K;
}

void TCamera::setIntrinsicMatrix(const Eigen::Matrix3d& K) {
  fx = K(0, 0);
  fy = K(1, 1);
  cx = K(0, 2);
  cy = K(1, 2);
}

Eigen::Vector2d undistortPlumbBob(const TCamera& cam, double xd, double yd) {
  const auto& d = cam.dist;
  double x = xd, y = yd;
  for (int iter = 0; iter < 5; ++iter) {
    const double r2 = x * x + y * y;
    const double radial_num = 1 + ((d[4] * r2 + d[1]) * r2 + d[0]) * r2;
    const double radial_den = 1 + ((d[7] * r2 + d[6]) * r2 + d[5]) * r2;
    const double icdist = radial_den / radial_num;
    const double dx = 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x);
    const double dy = d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y;
    x = (xd - dx) * icdist;
    y = (yd - dy) * icdist;
  }
  return {x, y};
}

}  // namespace rangemap
