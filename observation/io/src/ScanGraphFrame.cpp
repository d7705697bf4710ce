#include <rangemap/observation/io/ScanGraphReader.h>
#include <rangemap/observation/io/ScanLogReader.h>

#include <algorithm>

#include <cmath>

// octomath's arithmetic, operation for operation, in float (this file is compiled with
// -ffp-contract=off: a fused multiply-add would round differently): graph2tree's points are the
// floats these operations give, and a tree built from any other rounding of them differs from
// graph2tree's wherever a point lies within a rounding of a voxel border.
namespace rangemap::io {
namespace {

struct Quat {
  float u, x, y, z;
};

/// octomath::Quaternion::operator*, its terms in its order.
Quat operator*(const Quat& a, const Quat& b) {
  return {a.u * b.u - a.x * b.x - a.y * b.y - a.z * b.z, a.y * b.z - b.y * a.z + a.u * b.x + b.u * a.x,
          a.z * b.x - b.z * a.x + a.u * b.y + b.u * a.y, a.x * b.y - b.x * a.y + a.u * b.z + b.u * a.z};
}

Quat conjugate(const Quat& q) { return {q.u, -q.x, -q.y, -q.z}; }

/// octomath::Quaternion::normalized: the norm summed in double over float squares, then each
/// part divided by it as a float.
Quat normalized(const Quat& q) {
  double n = 0;
  for (const float v : {q.u, q.x, q.y, q.z}) n += v * v;
  const auto len = float(std::sqrt(n));
  if (!(double(len) > 0)) return q;
  return {q.u / len, q.x / len, q.y / len, q.z / len};
}

/// octomath::Quaternion::rotate: q·(0, v)·q̄.
Eigen::Vector3f rotate(const Quat& q, const Eigen::Vector3f& v) {
  const Quat r = q * Quat{0, v.x(), v.y(), v.z()} * conjugate(q);
  return {r.x, r.y, r.z};
}

/// octomath::Pose6D::transform: rotate, then add the translation.
Eigen::Vector3f transform(const Quat& q, const Eigen::Vector3f& t, const Eigen::Vector3f& v) {
  const Eigen::Vector3f r = rotate(q, v);
  return {r.x() + t.x(), r.y() + t.y(), r.z() + t.z()};
}

}  // namespace

Eigen::Vector3f toWorldFrameAsGraph2tree(const ScanGraphNode& node, std::vector<Eigen::Vector3f>& world, bool points_global) {
  const Eigen::Vector3f& t = node.translation;
  if (points_global) {
    if (&world != &node.points) world = node.points;
    return t;
  }
  world.resize(node.points.size());
  const Quat q{node.rotation[0], node.rotation[1], node.rotation[2], node.rotation[3]};
  // Pose6D::inv(): the normalized conjugate, and the translation -t rotated by it.
  const Quat q_inv = normalized(conjugate(q));
  const Eigen::Vector3f t_inv = rotate(q_inv, Eigen::Vector3f(-t.x(), -t.y(), -t.z()));
  const Eigen::Vector3f sensor_origin = transform(q_inv, t_inv, t);  // the node frame's origin, as graph2tree finds it
  for (std::size_t i = 0; i < node.points.size(); ++i) world[i] = transform(q, t, node.points[i]);
  return transform(q, t, sensor_origin);
}

Eigen::Vector3f toWorldFrameAsGraph2tree(ScanGraphNode& node, bool points_global) {
  return toWorldFrameAsGraph2tree(node, node.points, points_global);  // each point read before it is written
}

Eigen::Vector4f octomathQuaternionFromEuler(double roll, double pitch, double yaw) {
  const double sr = std::sin(roll), sp = std::sin(pitch), sy = std::sin(yaw);
  const double cr = std::cos(roll), cp = std::cos(pitch), cy = std::cos(yaw);
  // The rotation matrix R = Rz(yaw)·Ry(pitch)·Rx(roll), each entry as octomath writes it.
  const double m00 = cy * cp, m01 = cy * sp * sr - sy * cr, m02 = cy * sp * cr + sy * sr;
  const double m10 = sy * cp, m11 = sy * sp * sr + cy * cr, m12 = sy * sp * cr - cy * sr;
  const double m20 = -sp, m21 = cp * sr, m22 = cp * cr;
  const auto part = [](double trace_term) { return float(std::sqrt(std::max(0., trace_term)) / 2.0); };
  const float u = part(1 + m00 + m11 + m22);
  const float x = part(1 + m00 - m11 - m22);
  const float y = part(1 - m00 + m11 - m22);
  const float z = part(1 - m00 - m11 + m22);
  return {u, (m21 - m12) >= 0 ? std::fabs(x) : -std::fabs(x), (m02 - m20) >= 0 ? std::fabs(y) : -std::fabs(y),
          (m10 - m01) >= 0 ? std::fabs(z) : -std::fabs(z)};
}

}  // namespace rangemap::io
