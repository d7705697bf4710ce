#include <rangemap/observation/ExternalStorageFiles.h>

#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/CompressedInputFile.h>
#include <rangemap/files/FileError.h>

#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace rangemap {
namespace {

static_assert(std::endian::native == std::endian::little,
              "MRPT files are little-endian; this reader copies bytes as they are");

// Neither MRPT nor any sensor produces range images this large; a larger header is corrupt.
constexpr std::uint32_t kMaxImageSide = 65535;

bool hasTextExtension(const std::string& path) {
  return path.size() >= 4 && path.compare(path.size() - 4, 4, ".txt") == 0;
}

void appendBytes(std::vector<std::uint8_t>& out, const void* p, std::size_t n) {
  const auto* b = static_cast<const std::uint8_t*>(p);
  out.insert(out.end(), b, b + n);
}

void appendFloatVector(std::vector<std::uint8_t>& out, const std::vector<float>& v) {
  const auto n = static_cast<std::uint32_t>(v.size());
  appendBytes(out, &n, sizeof n);
  appendBytes(out, v.data(), v.size() * sizeof(float));
}

void writeText(const std::string& path, const std::string& text) {
  writeFileAtomically(path, std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

/// Rows of numbers of a text matrix; blank lines and lines starting with '%' or '#' skipped.
std::vector<std::vector<double>> readTextMatrix(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open");
  std::vector<std::vector<double>> rows;
  std::string line;
  std::uint64_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::vector<double> row;
    const char* p = line.data();
    const char* end = p + line.size();
    while (p < end) {
      while (p < end && (*p == ' ' || *p == '\t' || *p == ',' || *p == '\r')) ++p;
      if (p == end || *p == '%' || *p == '#') break;
      double v = 0;
      const auto [next, ec] = std::from_chars(p, end, v);
      if (ec != std::errc()) throw FileError(path, "not a number: '" + std::string(p, end) + "'", {}, line_no);
      row.push_back(v);
      p = next;
    }
    if (row.empty()) continue;
    if (!rows.empty() && row.size() != rows.front().size()) {
      throw FileError(path, "row has " + std::to_string(row.size()) + " values, expected " +
                                std::to_string(rows.front().size()), {}, line_no);
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

void readPointsText(const std::string& path, std::vector<float>& x, std::vector<float>& y,
                    std::vector<float>& z) {
  const auto rows = readTextMatrix(path);
  x.clear(), y.clear(), z.clear();
  if (rows.empty()) return;
  if (rows.size() == 3) {  // MRPT 1.x/2.x: one row per coordinate (also the 3-point ambiguity)
    x.assign(rows[0].begin(), rows[0].end());
    y.assign(rows[1].begin(), rows[1].end());
    z.assign(rows[2].begin(), rows[2].end());
    return;
  }
  if (rows.front().size() != 3) {
    throw FileError(path, "expected 3 rows or 3 columns of coordinates, got " +
                              std::to_string(rows.size()) + "x" + std::to_string(rows.front().size()));
  }
  for (const auto& r : rows) {  // MRPT 3.x: one row per point
    x.push_back(static_cast<float>(r[0]));
    y.push_back(static_cast<float>(r[1]));
    z.push_back(static_cast<float>(r[2]));
  }
}

std::uint32_t readImageSide(CompressedInputFile& in, const char* what) {
  const std::uint64_t at = in.offset();
  const auto v = in.readValue<std::uint32_t>(what);
  if (v > kMaxImageSide) {
    throw FileError(in.path(), std::string(what) + " = " + std::to_string(v) + " is not plausible", at);
  }
  return v;
}

RangeImage readLegacyFloatMatrix(CompressedInputFile& in) {
  const std::uint64_t at = in.offset();
  const auto header = in.readValue<std::uint8_t>("object header");
  if ((header & 0x80) == 0) throw FileError(in.path(), "expected a framed CMatrix object", at);
  std::string name(header & 0x7f, '\0');
  in.readExact(name.data(), name.size(), "class name");
  if (name != "CMatrix" && name != "CMatrixF" && name != "mrpt::math::CMatrixF" &&
      name != "mrpt::math::CMatrix") {
    throw FileError(in.path(), "expected class CMatrix, found '" + name + "'", at);
  }
  const auto version = in.readValue<std::uint8_t>("CMatrix version");
  if (version != 0) {
    throw FileError(in.path(), "unsupported CMatrix version " + std::to_string(version), at);
  }
  const std::uint32_t rows = readImageSide(in, "rows");
  const std::uint32_t cols = readImageSide(in, "cols");
  std::vector<float> data;
  in.readArray(data, std::uint64_t{rows} * cols, "CMatrix elements");
  const std::uint64_t end_at = in.offset();
  if (in.readValue<std::uint8_t>("end-of-object marker") != 0x88) {
    throw FileError(in.path(), "end-of-object marker 0x88 missing after CMatrix", end_at);
  }
  return Eigen::Map<const RangeImage>(data.data(), rows, cols);
}

RangeImage readUnitsMatrix(CompressedInputFile& in, float rangeUnits) {
  const std::uint32_t rows = readImageSide(in, "rows");
  const std::uint32_t cols = readImageSide(in, "cols");
  std::vector<std::uint16_t> data;
  in.readArray(data, std::uint64_t{rows} * cols, "range values");
  RangeImage out(rows, cols);
  for (std::size_t i = 0; i < data.size(); ++i) out.data()[i] = static_cast<float>(data[i]) * rangeUnits;
  return out;
}

std::uint16_t toUnits(float metres, float rangeUnits) {
  if (!std::isfinite(metres) || metres <= 0) return 0;  // 0 is "no return" in MRPT ≥ 2.0
  const float u = std::round(metres / rangeUnits);
  if (u > 65535.0f) {
    throw std::range_error("range " + std::to_string(metres) + " m does not fit in uint16 units of " +
                           std::to_string(rangeUnits) + " m");
  }
  return static_cast<std::uint16_t>(u);
}

}  // namespace

void writeExternalPointsFile(const std::string& path, const std::vector<float>& x,
                             const std::vector<float>& y, const std::vector<float>& z) {
  if (x.size() != y.size() || x.size() != z.size()) {
    throw std::invalid_argument("writeExternalPointsFile: x, y, z sizes differ");
  }
  if (hasTextExtension(path)) {
    std::ostringstream os;
    os.precision(9);  // float round-trip precision
    for (const auto* v : {&x, &y, &z}) {
      for (std::size_t i = 0; i < v->size(); ++i) os << (i ? " " : "") << (*v)[i];
      os << '\n';
    }
    writeText(path, os.str());
    return;
  }
  std::vector<std::uint8_t> raw;
  raw.reserve(12 + 12 * x.size());
  appendFloatVector(raw, x);
  appendFloatVector(raw, y);
  appendFloatVector(raw, z);
  const auto gz = gzipCompress(raw);
  writeFileAtomically(path, gz);
}

void readExternalPointsFile(const std::string& path, std::vector<float>& x, std::vector<float>& y,
                            std::vector<float>& z) {
  if (hasTextExtension(path)) return readPointsText(path, x, y, z);
  CompressedInputFile in(path);
  std::uint32_t n[3];
  std::vector<float>* out[3] = {&x, &y, &z};
  for (int k = 0; k < 3; ++k) {
    n[k] = in.readValue<std::uint32_t>("point count");
    in.readArray(*out[k], n[k], "point coordinates");
  }
  if (n[0] != n[1] || n[0] != n[2]) {
    throw FileError(path, "x, y, z vectors have different lengths (" + std::to_string(n[0]) + ", " +
                              std::to_string(n[1]) + ", " + std::to_string(n[2]) + ")");
  }
}

void writeExternalRangeFile(const std::string& path, const RangeImage& metres, float rangeUnits) {
  if (!(rangeUnits > 0)) throw std::invalid_argument("rangeUnits must be > 0");
  const auto rows = static_cast<std::uint32_t>(metres.rows());
  const auto cols = static_cast<std::uint32_t>(metres.cols());
  if (hasTextExtension(path)) {
    std::ostringstream os;
    for (std::uint32_t r = 0; r < rows; ++r) {
      for (std::uint32_t c = 0; c < cols; ++c) {
        os << (c ? " " : "") << toUnits(metres(r, c), rangeUnits);
      }
      os << '\n';
    }
    writeText(path, os.str());
    return;
  }
  std::vector<std::uint8_t> raw;
  raw.reserve(8 + 2 * static_cast<std::size_t>(metres.size()));
  appendBytes(raw, &rows, sizeof rows);
  appendBytes(raw, &cols, sizeof cols);
  for (Eigen::Index i = 0; i < metres.size(); ++i) {
    const std::uint16_t u = toUnits(metres.data()[i], rangeUnits);
    appendBytes(raw, &u, sizeof u);
  }
  writeFileAtomically(path, gzipCompress(raw));
}

RangeImage readExternalRangeFile(const std::string& path, RangeFileEncoding encoding,
                                 float rangeUnits) {
  if (hasTextExtension(path)) {
    const auto rows = readTextMatrix(path);
    RangeImage out(static_cast<Eigen::Index>(rows.size()),
                   rows.empty() ? 0 : static_cast<Eigen::Index>(rows.front().size()));
    const double scale = encoding == RangeFileEncoding::units_uint16 ? rangeUnits : 1.0;
    for (Eigen::Index r = 0; r < out.rows(); ++r) {
      for (Eigen::Index c = 0; c < out.cols(); ++c) {
        out(r, c) = static_cast<float>(rows[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)] * scale);
      }
    }
    return out;
  }
  CompressedInputFile in(path);
  return encoding == RangeFileEncoding::legacy_float_matrix ? readLegacyFloatMatrix(in)
                                                            : readUnitsMatrix(in, rangeUnits);
}

}  // namespace rangemap
