// Reading PCD v0.7 (and v0.6 headers without VERSION), as PCL's PCDReader reads it: ascii,
// binary and binary_compressed data, any fields; x y z (float32 or float64) and a packed rgb or
// rgba are kept. Every count is checked against the bytes the file holds before anything is
// allocated from it.
#include "TextHeader.h"

#include <rangemap/files/CompressedInputFile.h>
#include <rangemap/files/FileError.h>
#include <rangemap/maps/io/PcdFile.h>

#include <lzf.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

namespace rangemap::io {
namespace {

constexpr std::size_t kLongestHeader = 64 * 1024;

struct PcdField {
  std::string name;
  std::size_t size = 4, count = 1;
  char type = 'F';
  std::size_t offset = 0;  // within a point's record
};

struct PcdHeader {
  std::vector<PcdField> fields;
  std::uint64_t width = 0, height = 1, points = 0;
  std::string data;
  std::size_t data_offset = 0, record = 0;
  const PcdField* x = nullptr;
  const PcdField* y = nullptr;
  const PcdField* z = nullptr;
  const PcdField* rgb = nullptr;
  Pose3D viewpoint;
};

/// VIEWPOINT tx ty tz qw qx qy qz.
Pose3D viewpointOf(const detail::HeaderLine& line, const std::string& path) {
  if (line.tokens.size() != 8) throw FileError(path, "VIEWPOINT does not give seven numbers (tx ty tz qw qx qy qz)", line.offset);
  double v[7];
  for (int i = 0; i < 7; ++i) v[i] = detail::headerNumber<double>(line.tokens[std::size_t(i) + 1], path, "VIEWPOINT number", line.offset);
  const Eigen::Vector4d q(v[3], v[4], v[5], v[6]);
  if (!Eigen::Map<const Eigen::Matrix<double, 7, 1>>(v).allFinite() || !(std::abs(q.norm() - 1.0) <= 1e-3)) {
    throw FileError(path, "VIEWPOINT is not finite or its quaternion is not of unit length", line.offset);
  }
  return Pose3D::FromQuaternion(v[0], v[1], v[2], v[3], v[4], v[5], v[6]);
}

void setPerField(PcdHeader& h, const detail::HeaderLine& line, const std::string& path) {
  const std::string_view key = line.tokens[0];
  if (key == "FIELDS" || key == "COLUMNS") {
    for (std::size_t i = 1; i < line.tokens.size(); ++i) h.fields.push_back({std::string(line.tokens[i])});
    return;
  }
  if (line.tokens.size() != h.fields.size() + 1) throw FileError(path, std::string(key) + " does not give one value per field", line.offset);
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    const std::string_view v = line.tokens[i + 1];
    if (key == "SIZE") h.fields[i].size = detail::headerNumber<std::size_t>(v, path, "field size", line.offset);
    if (key == "COUNT") h.fields[i].count = detail::headerNumber<std::size_t>(v, path, "field count", line.offset);
    if (key == "TYPE") h.fields[i].type = v.size() == 1 ? v[0] : '?';
  }
}

const PcdField* field(const PcdHeader& h, std::initializer_list<std::string_view> names) {
  for (const PcdField& f : h.fields) {
    for (std::string_view n : names) {
      if (f.name == n) return &f;
    }
  }
  return nullptr;
}

void checkFields(PcdHeader& h, const std::string& path) {
  for (PcdField& f : h.fields) {
    const bool size_ok = f.size == 1 || f.size == 2 || f.size == 4 || f.size == 8;
    if (!size_ok || (f.type != 'F' && f.type != 'I' && f.type != 'U') || f.count == 0 || f.count > 1'000'000 || (f.type == 'F' && f.size < 4)) {
      throw FileError(path, "field " + f.name + " has an invalid SIZE, TYPE or COUNT", 0);
    }
    f.offset = h.record;
    h.record += f.size * f.count;
  }
  h.x = field(h, {"x"}), h.y = field(h, {"y"}), h.z = field(h, {"z"}), h.rgb = field(h, {"rgb", "rgba"});
  for (const PcdField* c : {h.x, h.y, h.z}) {
    if (!c || c->type != 'F' || c->count != 1) throw FileError(path, "no float x, y and z fields", 0);
  }
  if (h.rgb && (h.rgb->size != 4 || h.rgb->count != 1)) h.rgb = nullptr;  // not a packed colour: ignored
  std::uint64_t cells = 0;
  if (__builtin_mul_overflow(h.width, h.height, &cells) || h.points != cells) {
    throw FileError(path, "POINTS " + std::to_string(h.points) + " is not WIDTH × HEIGHT = " + std::to_string(h.width * h.height), 0);
  }
}

PcdHeader parseHeader(std::string_view bytes, const std::string& path) {
  PcdHeader h;
  std::size_t pos = 0;
  detail::HeaderLine line;
  bool has_points = false;
  while (h.data.empty()) {
    if (!detail::nextHeaderLine(bytes, pos, kLongestHeader, line)) throw FileError(path, "not a PCD file: no DATA line in the header", pos);
    if (line.tokens.empty() || line.tokens[0].starts_with("#")) continue;
    const std::string_view key = line.tokens[0];
    const std::string_view value = line.tokens.size() > 1 ? line.tokens[1] : "";
    if (key == "FIELDS" || key == "COLUMNS" || key == "SIZE" || key == "TYPE" || key == "COUNT") {
      setPerField(h, line, path);
    } else if (key == "WIDTH") {
      h.width = detail::headerNumber<std::uint64_t>(value, path, "WIDTH", line.offset);
    } else if (key == "HEIGHT") {
      h.height = detail::headerNumber<std::uint64_t>(value, path, "HEIGHT", line.offset);
    } else if (key == "POINTS") {
      h.points = detail::headerNumber<std::uint64_t>(value, path, "POINTS", line.offset);
      has_points = true;
    } else if (key == "DATA") {
      h.data = value;
    } else if (key == "VIEWPOINT") {
      h.viewpoint = viewpointOf(line, path);
    } else if (key != "VERSION") {
      throw FileError(path, "not a PCD file: unknown header line \"" + std::string(key) + "\"", line.offset);
    }
  }
  if (!has_points && __builtin_mul_overflow(h.width, h.height, &h.points)) throw FileError(path, "WIDTH × HEIGHT overflows", 0);
  h.data_offset = pos;
  checkFields(h, path);
  return h;
}

template <class T>
T scalarAt(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

RGB8 colourOf(std::uint32_t packed) {
  return {std::uint8_t(packed >> 16), std::uint8_t(packed >> 8), std::uint8_t(packed)};
}

/// Records of `record` bytes, one per point, or planes of each field (binary_compressed).
MapCloud cloudOfRecords(const PcdHeader& h, const char* data, bool planar) {
  std::vector<Eigen::Vector3d> points(h.points);
  std::vector<RGB8> colours(h.rgb ? h.points : 0);
  const auto at = [&](const PcdField& f, std::size_t i) {
    return planar ? data + f.offset * h.points + i * f.size : data + i * h.record + f.offset;
  };
  for (std::size_t i = 0; i < h.points; ++i) {
    const auto c = [&](const PcdField& f) { return f.size == 8 ? scalarAt<double>(at(f, i)) : double(scalarAt<float>(at(f, i))); };
    points[i] = {c(*h.x), c(*h.y), c(*h.z)};
    if (h.rgb) colours[i] = colourOf(scalarAt<std::uint32_t>(at(*h.rgb, i)));
  }
  return mapCloudOfWorldPoints(points, std::move(colours));
}

MapCloud binaryCloud(const PcdHeader& h, std::string_view bytes, const std::string& path) {
  if ((bytes.size() - h.data_offset) / (h.record ? h.record : 1) < h.points) {
    throw FileError(path, "binary data ends before the header's " + std::to_string(h.points) + " points (truncated file?)", bytes.size());
  }
  return cloudOfRecords(h, bytes.data() + h.data_offset, false);
}

MapCloud compressedCloud(const PcdHeader& h, std::string_view bytes, const std::string& path) {
  const std::size_t at = h.data_offset;
  if (bytes.size() - at < 8) throw FileError(path, "binary_compressed data without its sizes", at);
  const auto compressed = scalarAt<std::uint32_t>(bytes.data() + at), raw = scalarAt<std::uint32_t>(bytes.data() + at + 4);
  if (raw % h.record != 0 || raw / h.record != h.points) {
    throw FileError(path, "binary_compressed data of " + std::to_string(raw) + " bytes for " + std::to_string(h.points) + " points", at + 4);
  }
  // LZF expands a byte to at most 264/3: a size beyond that is a corrupt field, not data.
  if (compressed > bytes.size() - at - 8 || std::uint64_t(raw) > 100 * std::uint64_t(compressed) + 1024) {
    throw FileError(path, "binary_compressed sizes do not fit the file (truncated or corrupt)", at);
  }
  std::vector<char> planes(raw);
  if (raw && lzf_decompress(bytes.data() + at + 8, compressed, planes.data(), raw) != raw) {
    throw FileError(path, "LZF data is corrupt", at + 8);
  }
  return cloudOfRecords(h, planes.data(), true);
}

/// One ascii value of a field (PCL writes a float-typed rgb as the float with the colour's bits).
double asciiValue(std::string_view token, const PcdField& f, const std::string& path, std::size_t offset) {
  if (token == "nan" || token == "NaN") return std::numeric_limits<double>::quiet_NaN();
  if (f.type == 'F' && f.size == 4 && (f.name == "rgb" || f.name == "rgba")) {
    const auto v = detail::headerNumber<float>(token, path, "rgb value", offset);
    return double(scalarAt<std::uint32_t>(reinterpret_cast<const char*>(&v)));
  }
  return detail::headerNumber<double>(token, path, ("value of field " + f.name).c_str(), offset);
}

MapCloud asciiCloud(const PcdHeader& h, std::string_view bytes, const std::string& path) {
  std::vector<std::size_t> column(h.fields.size());
  for (std::size_t i = 0, c = 0; i < h.fields.size(); c += h.fields[i].count, ++i) column[i] = c;
  std::vector<Eigen::Vector3d> points;
  std::vector<RGB8> colours;
  points.reserve(std::min<std::uint64_t>(h.points, bytes.size() / 6 + 1));
  std::size_t pos = h.data_offset;
  detail::HeaderLine line;
  while (points.size() < h.points) {
    if (!detail::nextHeaderLine(bytes, pos, bytes.size(), line, true)) {
      throw FileError(path, "ascii data ends after " + std::to_string(points.size()) + " of " + std::to_string(h.points) + " points", pos);
    }
    if (line.tokens.empty()) continue;
    if (line.tokens.size() != column.back() + h.fields.back().count) throw FileError(path, "a point line without one value per field", line.offset);
    const auto value = [&](const PcdField* f) { return asciiValue(line.tokens[column[std::size_t(f - h.fields.data())]], *f, path, line.offset); };
    points.emplace_back(value(h.x), value(h.y), value(h.z));
    if (h.rgb) {
      const double packed = value(h.rgb);
      colours.push_back(colourOf(packed >= 0 && packed < 4294967296.0 ? static_cast<std::uint32_t>(packed) : 0));
    }
  }
  return mapCloudOfWorldPoints(points, std::move(colours));
}

}  // namespace

Pose3D readPcdViewpoint(const std::string& path) {
  CompressedInputFile in(path);
  std::string header(kLongestHeader, '\0');
  header.resize(in.read(header.data(), header.size()));
  return parseHeader(header, path).viewpoint;
}

MapCloud readPcd(const std::string& path, Pose3D* viewpoint) {
  const std::string bytes = readAllBytes(path);
  const PcdHeader h = parseHeader(bytes, path);
  if (viewpoint) *viewpoint = h.viewpoint;
  if (h.data == "ascii") return asciiCloud(h, bytes, path);
  if (h.data == "binary") return binaryCloud(h, bytes, path);
  if (h.data == "binary_compressed") return compressedCloud(h, bytes, path);
  throw FileError(path, "unknown DATA encoding \"" + h.data + "\"", h.data_offset);
}

}  // namespace rangemap::io
