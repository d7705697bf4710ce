#include "MrptClasses.h"

#include <rangemap/files/ColourConversion.h>
#include <rangemap/files/ImageFiles.h>

#include <zlib.h>

#include <cstring>
#include <string>

namespace rangemap::io::detail {
namespace {

cv::Mat decodeJpeg(MrptArchive& ar, std::uint64_t at) {
  const auto n = ar.read<std::uint32_t>("JPEG size");
  if (n > kMaxImageBytes) ar.fail("JPEG size " + std::to_string(n) + " is not plausible", at);
  std::vector<std::uint8_t> bytes;
  ar.readArray(bytes, n, "JPEG data");
  try {
    return decodeImage(bytes, ImageMode::unchanged);
  } catch (const std::runtime_error& e) {
    ar.fail(std::string("CImage: the JPEG data does not decode (") + e.what() + ")", at);
  }
}

/// Rows of `row_bytes` useful bytes each, `stride` apart, into a packed image of `type`.
cv::Mat packRows(const std::vector<std::uint8_t>& data, int w, int h, int type, std::size_t row_bytes, std::size_t stride) {
  cv::Mat img(h, w, type);
  for (int r = 0; r < h; ++r) std::memcpy(img.ptr(r), data.data() + std::size_t(r) * stride, row_bytes);
  return img;
}

cv::Mat readGreyV2to9(MrptArchive& ar, std::uint8_t version, std::uint64_t at) {
  const auto w = ar.read<std::int32_t>("image width"), h = ar.read<std::int32_t>("image height");
  checkSide(ar, w, "image width", at);
  checkSide(ar, h, "image height", at);
  ar.read<std::int32_t>("image origin");
  const auto size = ar.read<std::int32_t>("image size");
  int depth = 0;
  if (version >= 9) depth = ar.read<std::int32_t>("pixel depth");
  if (depth != 0 && depth != 2) ar.fail("CImage: unsupported grey pixel depth " + std::to_string(depth), at);
  const std::size_t bpp = depth == 2 ? 2 : 1;
  const std::size_t row_bytes = std::size_t(w) * bpp;
  if (size < 0 || std::uint64_t(size) > kMaxImageBytes || std::size_t(size) < row_bytes * std::size_t(h)) {
    ar.fail("CImage: image size " + std::to_string(size) + " does not fit " + std::to_string(w) + "x" + std::to_string(h), at);
  }
  const bool zip = version >= 5 ? ar.readBool("isZip") : (version == 3 || (version == 4 && size > 16384));
  std::vector<std::uint8_t> data;
  if (zip) {
    const auto zlen = ar.read<std::uint32_t>("compressed size");
    // Deflate cannot compress more than 1032:1; a larger claim is corrupt, not a big image.
    if (zlen > kMaxImageBytes || std::uint64_t(size) > std::uint64_t(zlen) * 1032 + 64) {
      ar.fail("CImage: compressed size " + std::to_string(zlen) + " cannot hold " + std::to_string(size) + " bytes", at);
    }
    std::vector<std::uint8_t> z;
    ar.readArray(z, zlen, "compressed image");
    data.resize(static_cast<std::size_t>(size));
    uLongf out_len = static_cast<uLongf>(data.size());
    if (uncompress(data.data(), &out_len, z.data(), zlen) != Z_OK || out_len != data.size()) {
      ar.fail("CImage: the zlib data does not inflate to " + std::to_string(size) + " bytes", at);
    }
  } else {
    ar.readArray(data, static_cast<std::uint64_t>(size), "grey pixels");
  }
  if (h == 0 || w == 0) return {};
  return packRows(data, w, h, bpp == 2 ? CV_16UC1 : CV_8UC1, row_bytes, std::size_t(size) / std::size_t(h));
}

cv::Mat readColourV2to9(MrptArchive& ar, std::uint8_t version, std::uint64_t at) {
  if (version < 7) return decodeJpeg(ar, at);
  const auto w = ar.read<std::int32_t>("image width"), h = ar.read<std::int32_t>("image height");
  if (w >= 1 && h >= 1) return decodeJpeg(ar, at);
  if (w < 0 && h < 0 && version >= 8) {
    checkSide(ar, -std::int64_t(w), "image width", at);
    checkSide(ar, -std::int64_t(h), "image height", at);
    cv::Mat img(-h, -w, CV_8UC3);
    for (int r = 0; r < img.rows; ++r) ar.readBytes(img.ptr(r), std::size_t(img.cols) * 3, "BGR pixels");
    return img;
  }
  return {};
}

MrptImage readImageV10(MrptArchive& ar, std::uint64_t at) {
  MrptImage out;
  if (ar.readBool("isExternal")) {
    out.external_file = ar.readString("external image file");
    return out;
  }
  const bool colour = ar.readBool("hasColor");
  const auto w = ar.read<std::int32_t>("image width"), h = ar.read<std::int32_t>("image height");
  checkSide(ar, w, "image width", at);
  checkSide(ar, h, "image height", at);
  if (colour) {
    cv::Mat rgb(h, w, CV_8UC3);
    for (int r = 0; r < h; ++r) ar.readBytes(rgb.ptr(r), std::size_t(w) * 3, "RGB pixels");
    out.pixels = swapRedAndBlue(rgb);
    return out;
  }
  const auto size = ar.read<std::uint32_t>("image size");
  const auto depth = ar.read<std::int32_t>("pixel depth");
  const std::size_t bpp = depth == 2 ? 2 : (depth == 0 ? 1 : 0);
  if (bpp == 0) ar.fail("CImage: unsupported grey pixel depth " + std::to_string(depth), at);
  if (size != std::uint64_t(w) * std::uint64_t(h) * bpp) ar.fail("CImage: image size does not match its dimensions", at);
  std::vector<std::uint8_t> data;
  ar.readArray(data, size, "grey pixels");
  if (h > 0 && w > 0) out.pixels = packRows(data, w, h, bpp == 2 ? CV_16UC1 : CV_8UC1, std::size_t(w) * bpp, std::size_t(w) * bpp);
  return out;
}

}  // namespace

void checkSide(MrptArchive& ar, std::int64_t v, const char* what, std::uint64_t at) {
  if (v < 0 || v > kMaxImageSide) ar.fail(std::string(what) + " = " + std::to_string(v) + " is not plausible", at);
}

MrptImage readImage(MrptArchive& ar) {
  const ObjectHeader h = ar.expectHeader({"CImage"}, "a CImage");
  MrptImage out;
  switch (h.version) {
    case 0: {
      const auto w = ar.read<std::uint32_t>("image width"), hh = ar.read<std::uint32_t>("image height");
      const auto channels = ar.read<std::uint32_t>("channels");
      ar.read<std::uint8_t>("originTopLeft");
      const auto len = ar.read<std::uint32_t>("image bytes");
      checkSide(ar, w, "image width", h.offset);
      checkSide(ar, hh, "image height", h.offset);
      if ((channels != 1 && channels != 3) || len > kMaxImageBytes || len < std::uint64_t(w) * hh * channels) {
        ar.fail("CImage v0: inconsistent size fields", h.offset);
      }
      std::vector<std::uint8_t> data;
      ar.readArray(data, len, "pixels");
      if (hh > 0) out.pixels = packRows(data, int(w), int(hh), channels == 3 ? CV_8UC3 : CV_8UC1, std::size_t(w) * channels, len / hh);
      break;
    }
    case 1:
      out.pixels = decodeJpeg(ar, h.offset);
      break;
    case 2: case 3: case 4: case 5: case 6: case 7: case 8: case 9:
      if (h.version >= 6 && ar.readBool("isExternal")) {
        out.external_file = ar.readString("external image file");
        break;
      }
      out.pixels = ar.read<std::uint8_t>("hasColor") ? readColourV2to9(ar, h.version, h.offset) : readGreyV2to9(ar, h.version, h.offset);
      break;
    case 10:
      out = readImageV10(ar, h.offset);
      break;
    case 100:
      if (ar.readBool("isExternal")) out.external_file = ar.readString("external image file");
      break;
    default:
      ar.fail("CImage: unsupported version " + std::to_string(h.version), h.offset);
  }
  ar.readEndMarker(h);
  return out;
}

}  // namespace rangemap::io::detail
