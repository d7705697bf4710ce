#pragma once

#include <rangemap/observation/Observation3DRangeScan.h>
#include <rangemap/observation/RangeImage.h>

#include <string>
#include <vector>

namespace rangemap {

/// The files in which MRPT keeps the points and range image of a delayed-load
/// CObservation3DRangeScan (mrpt-reference.md §2.5). The extension picks the encoding: ".txt"
/// is text, anything else is binary. Binary files are read plain, gzip or zstd (by their magic
/// bytes) and written gzip, as MRPT 1.x/2.x do. Writes are atomic. Errors are FileErrors that
/// name the file and the byte offset or line.

/// Binary: three MRPT vectors (uint32 n, n float32), x then y then z. Text: 3 rows × N columns
/// (MRPT 1.x/2.x); a file of N rows × 3 columns (MRPT 3.x) is read too.
void writeExternalPointsFile(const std::string& path, const std::vector<float>& x,
                             const std::vector<float>& y, const std::vector<float>& z);
void readExternalPointsFile(const std::string& path, std::vector<float>& x, std::vector<float>& y,
                            std::vector<float>& z);

/// Binary units_uint16: uint32 rows, uint32 cols, rows·cols uint16 (value × rangeUnits metres).
/// Binary legacy_float_matrix: one framed CMatrix/CMatrixF of float metres. Text: a matrix of
/// integer units (units_uint16) or of metres (legacy). Writing always uses units_uint16 and
/// throws std::range_error if a range does not fit in 0..65535 units.
void writeExternalRangeFile(const std::string& path, const RangeImage& metres, float rangeUnits);
RangeImage readExternalRangeFile(const std::string& path, RangeFileEncoding encoding,
                                 float rangeUnits);

}  // namespace rangemap
