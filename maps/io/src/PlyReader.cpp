// Reading PLY 1.0 point clouds: ascii, binary_little_endian and binary_big_endian; the vertex
// element's x y z (any numeric type) and red green blue (or r g b, diffuse_red …) are kept,
// other properties and elements stepped over. Counts are checked against the bytes the file
// holds before anything is allocated from them.
#include "TextHeader.h"

#include <rangemap/files/CompressedInputFile.h>
#include <rangemap/files/FileError.h>
#include <rangemap/maps/io/PlyFile.h>

#include <algorithm>
#include <cstring>
#include <optional>

namespace rangemap::io {
namespace {

constexpr std::size_t kLongestHeader = 64 * 1024;

enum class PlyFormat { ascii, little_endian, big_endian };

struct PlyProperty {
  std::string name;
  char kind = 'f';  // 'i' signed, 'u' unsigned, 'f' floating
  std::size_t size = 4;
  bool list = false;
  char count_kind = 'u';  // a list's length type
  std::size_t count_size = 1;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::ascii;
  std::vector<PlyElement> elements;
  std::size_t data_offset = 0;
};

std::optional<PlyProperty> scalarType(std::string_view t) {
  static const std::pair<std::string_view, PlyProperty> kTypes[] = {
      {"char", {"", 'i', 1}},   {"int8", {"", 'i', 1}},    {"uchar", {"", 'u', 1}},   {"uint8", {"", 'u', 1}},
      {"short", {"", 'i', 2}},  {"int16", {"", 'i', 2}},   {"ushort", {"", 'u', 2}},  {"uint16", {"", 'u', 2}},
      {"int", {"", 'i', 4}},    {"int32", {"", 'i', 4}},   {"uint", {"", 'u', 4}},    {"uint32", {"", 'u', 4}},
      {"float", {"", 'f', 4}},  {"float32", {"", 'f', 4}}, {"double", {"", 'f', 8}},  {"float64", {"", 'f', 8}}};
  for (const auto& [name, p] : kTypes) {
    if (name == t) return p;
  }
  return std::nullopt;
}

void addProperty(PlyHeader& h, const detail::HeaderLine& line, const std::string& path) {
  if (h.elements.empty()) throw FileError(path, "a property before any element", line.offset);
  const bool list = line.tokens.size() == 5 && line.tokens[1] == "list";
  if (line.tokens.size() != (list ? 5u : 3u)) throw FileError(path, "malformed property line", line.offset);
  auto type = scalarType(line.tokens[list ? 3 : 1]);
  const auto count = list ? scalarType(line.tokens[2]) : scalarType("uchar");
  if (!type || !count || count->kind == 'f') throw FileError(path, "unknown property type", line.offset);
  type->name = std::string(line.tokens.back());
  type->list = list;
  type->count_kind = count->kind;
  type->count_size = count->size;
  h.elements.back().properties.push_back(*type);
}

PlyHeader parseHeader(std::string_view bytes, const std::string& path) {
  PlyHeader h;
  std::size_t pos = 0;
  detail::HeaderLine line;
  if (!detail::nextHeaderLine(bytes, pos, kLongestHeader, line) || line.tokens.size() != 1 || line.tokens[0] != "ply") {
    throw FileError(path, "not a PLY file: the first line must be \"ply\"", 0);
  }
  bool has_format = false;
  while (true) {
    if (!detail::nextHeaderLine(bytes, pos, kLongestHeader, line)) throw FileError(path, "PLY header without end_header", pos);
    if (line.tokens.empty() || line.tokens[0] == "comment" || line.tokens[0] == "obj_info") continue;
    const std::string_view key = line.tokens[0];
    if (key == "end_header") break;
    if (key == "format" && line.tokens.size() == 3) {
      const std::string_view f = line.tokens[1];
      h.format = f == "ascii" ? PlyFormat::ascii : f == "binary_little_endian" ? PlyFormat::little_endian : PlyFormat::big_endian;
      if (f != "ascii" && f != "binary_little_endian" && f != "binary_big_endian") throw FileError(path, "unknown PLY format", line.offset);
      has_format = true;
    } else if (key == "element" && line.tokens.size() == 3) {
      h.elements.push_back({std::string(line.tokens[1]), detail::headerNumber<std::uint64_t>(line.tokens[2], path, "element count", line.offset), {}});
    } else if (key == "property") {
      addProperty(h, line, path);
    } else {
      throw FileError(path, "unknown PLY header line \"" + std::string(key) + "\"", line.offset);
    }
  }
  if (!has_format) throw FileError(path, "PLY header without a format line", 0);
  for (const PlyElement& e : h.elements) {
    if (e.count > 0 && e.properties.empty()) throw FileError(path, "element " + e.name + " has no properties", 0);
  }
  h.data_offset = pos;
  return h;
}

/// Binary data as a cursor: every read is bounds-checked, values are swapped from big-endian.
class BinaryCursor {
 public:
  BinaryCursor(std::string_view bytes, std::size_t pos, bool big_endian, const std::string& path)
      : bytes_(bytes), pos_(pos), big_(big_endian), path_(path) {}

  double scalar(const PlyProperty& p) {
    if (bytes_.size() - pos_ < p.size) throw FileError(path_, "binary data ends in the middle of an element (truncated file?)", pos_);
    unsigned char b[8];
    std::memcpy(b, bytes_.data() + pos_, p.size);
    if (big_) std::reverse(b, b + p.size);
    pos_ += p.size;
    return decode(b, p);
  }
  std::size_t pos() const { return pos_; }

 private:
  static double decode(const unsigned char* b, const PlyProperty& p) {
    if (p.kind == 'f') return p.size == 8 ? load<double>(b) : double(load<float>(b));
    if (p.kind == 'u') return p.size == 1 ? b[0] : p.size == 2 ? double(load<std::uint16_t>(b)) : double(load<std::uint32_t>(b));
    return p.size == 1 ? double(std::int8_t(b[0])) : p.size == 2 ? double(load<std::int16_t>(b)) : double(load<std::int32_t>(b));
  }
  template <class T>
  static T load(const unsigned char* b) {
    T v;
    std::memcpy(&v, b, sizeof v);
    return v;
  }
  std::string_view bytes_;
  std::size_t pos_;
  bool big_;
  const std::string& path_;
};

/// A colour channel: uchar-like values as they are, floating ones in [0, 1] scaled (some writers
/// store float colours), anything out of range clamped.
std::uint8_t channel(double v, const PlyProperty& p) {
  if (p.kind == 'f') v *= 255.0;
  return v >= 255.0 ? 255 : v > 0.0 ? static_cast<std::uint8_t>(v + 0.5) : 0;
}

/// Where the vertex element keeps x y z and the colour.
struct VertexColumns {
  int x = -1, y = -1, z = -1, r = -1, g = -1, b = -1;
};

VertexColumns columnsOf(const PlyElement& e, const std::string& path) {
  VertexColumns c;
  for (int i = 0; i < int(e.properties.size()); ++i) {
    const std::string& n = e.properties[std::size_t(i)].name;
    if (e.properties[std::size_t(i)].list) throw FileError(path, "a list property in the vertex element", 0);
    if (n == "x") c.x = i;
    if (n == "y") c.y = i;
    if (n == "z") c.z = i;
    if (n == "red" || n == "r" || n == "diffuse_red") c.r = i;
    if (n == "green" || n == "g" || n == "diffuse_green") c.g = i;
    if (n == "blue" || n == "b" || n == "diffuse_blue") c.b = i;
  }
  if (c.x < 0 || c.y < 0 || c.z < 0) throw FileError(path, "the vertex element has no x, y and z", 0);
  return c;
}

/// One element's values: from the next ascii line or the binary cursor (list lengths included).
class ElementValues {
 public:
  ElementValues(const PlyHeader& h, std::string_view bytes, const std::string& path)
      : ascii_(h.format == PlyFormat::ascii), bytes_(bytes), path_(path), pos_(h.data_offset),
        cursor_(bytes, h.data_offset, h.format == PlyFormat::big_endian, path) {}

  /// The scalar values of the next element (lists are read and dropped).
  const std::vector<double>& next(const PlyElement& e) {
    values_.clear();
    if (ascii_) {
      if (!detail::nextHeaderLine(bytes_, pos_, bytes_.size(), line_, true)) throw FileError(path_, "ascii data ends early (truncated file?)", pos_);
      std::size_t t = 0;
      for (const PlyProperty& p : e.properties) {
        const std::size_t n = p.list ? std::size_t(token(t++)) : 1;
        for (std::size_t k = 0; k < n; ++k) values_.push_back(token(t++));
      }
      return values_;
    }
    for (const PlyProperty& p : e.properties) {
      if (!p.list) {
        values_.push_back(cursor_.scalar(p));
        continue;
      }
      // Lists (faces, say) are stepped over; every item read is bounds-checked.
      const double n = cursor_.scalar(PlyProperty{"", p.count_kind, p.count_size, false, 'u', 1});
      if (n < 0) throw FileError(path_, "a negative list length", cursor_.pos());
      for (double k = 0; k < n; ++k) cursor_.scalar(p);
    }
    return values_;
  }

 private:
  double token(std::size_t t) {
    if (t >= line_.tokens.size()) throw FileError(path_, "an element line with too few values", line_.offset);
    return detail::headerNumber<double>(line_.tokens[t], path_, "value", line_.offset);
  }
  bool ascii_;
  std::string_view bytes_;
  const std::string& path_;
  std::size_t pos_;
  detail::HeaderLine line_;
  BinaryCursor cursor_;
  std::vector<double> values_;
};

}  // namespace

MapCloud readPly(const std::string& path) {
  const std::string bytes = readAllBytes(path);
  const PlyHeader h = parseHeader(bytes, path);
  ElementValues values(h, bytes, path);
  for (const PlyElement& e : h.elements) {
    if (e.name != "vertex") {
      for (std::uint64_t i = 0; i < e.count; ++i) values.next(e);
      continue;
    }
    const VertexColumns c = columnsOf(e, path);
    const bool colour = c.r >= 0 && c.g >= 0 && c.b >= 0;
    std::vector<Eigen::Vector3d> points;
    std::vector<RGB8> colours;
    points.reserve(std::min<std::uint64_t>(e.count, bytes.size() / 3 + 1));
    for (std::uint64_t i = 0; i < e.count; ++i) {
      const std::vector<double>& v = values.next(e);
      points.emplace_back(v[std::size_t(c.x)], v[std::size_t(c.y)], v[std::size_t(c.z)]);
      if (colour) {
        const auto& p = e.properties;
        colours.push_back({channel(v[std::size_t(c.r)], p[std::size_t(c.r)]), channel(v[std::size_t(c.g)], p[std::size_t(c.g)]),
                           channel(v[std::size_t(c.b)], p[std::size_t(c.b)])});
      }
    }
    return mapCloudOfWorldPoints(points, std::move(colours));
  }
  throw FileError(path, "no vertex element", 0);
}

}  // namespace rangemap::io
