#include "KeptBlobs.h"

#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/FileError.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string_view>

namespace rangemap::detail {
namespace {

constexpr std::string_view kMagic = "rangemap kept scan 1\n";
constexpr std::size_t kHeaderBytes = kMagic.size() + 3 * sizeof(std::uint64_t);

void appendSize(std::vector<std::uint8_t>& out, std::uint64_t n) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(n >> (8 * i)));
}

std::uint64_t sizeAt(const std::vector<char>& bytes, std::size_t at) {
  std::uint64_t n = 0;
  for (int i = 7; i >= 0; --i) n = (n << 8) | static_cast<std::uint8_t>(bytes[at + std::size_t(i)]);
  return n;
}

}  // namespace

void writeKeptBlobs(const std::filesystem::path& path, const KeptBlobs& blobs) {
  std::vector<std::uint8_t> out(kMagic.begin(), kMagic.end());
  const std::array<const std::vector<char>*, 3> parts{&blobs.range_image, &blobs.points, &blobs.intensity};
  for (const auto* part : parts) appendSize(out, part->size());
  for (const auto* part : parts) out.insert(out.end(), part->begin(), part->end());
  writeFileAtomically(path.string(), out);
}

KeptBlobs readKeptBlobs(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path.string(), "cannot open the kept scan (was the spill folder cleaned?)");
  const std::vector<char> bytes{std::istreambuf_iterator<char>(in), {}};
  if (bytes.size() < kHeaderBytes || std::memcmp(bytes.data(), kMagic.data(), kMagic.size()) != 0) {
    throw FileError(path.string(), "not a kept scan of a RemappableMap", 0);
  }
  KeptBlobs blobs;
  std::size_t at = kHeaderBytes;
  const std::array<std::vector<char>*, 3> parts{&blobs.range_image, &blobs.points, &blobs.intensity};
  for (std::size_t p = 0; p < parts.size(); ++p) {
    const std::uint64_t n = sizeAt(bytes, kMagic.size() + 8 * p);
    if (n > bytes.size() - at) throw FileError(path.string(), "the kept scan is truncated", at);
    parts[p]->assign(bytes.begin() + std::ptrdiff_t(at), bytes.begin() + std::ptrdiff_t(at + n));
    at += n;
  }
  if (at != bytes.size()) throw FileError(path.string(), "trailing bytes after the kept scan", at);
  return blobs;
}

}  // namespace rangemap::detail
