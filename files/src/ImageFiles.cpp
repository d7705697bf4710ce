#include <rangemap/files/ImageFiles.h>

#include <rangemap/files/ColourConversion.h>
#include <rangemap/files/FileError.h>

#include "PngFastPath.h"

#include <png.h>
#include <turbojpeg.h>

#include <bit>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <stdexcept>

namespace rangemap {
namespace {

void checkSize(std::uint64_t w, std::uint64_t h, const char* format) {
  if (w == 0 || h == 0 || w > kMaxImageSide || h > kMaxImageSide || w * h > kMaxImagePixels) {
    throw std::runtime_error(std::string(format) + " image of " + std::to_string(w) + "x" + std::to_string(h) +
                             " pixels is empty or implausibly large");
  }
}

// ---- PNG (libpng) --------------------------------------------------------------------------
// libpng reports errors by longjmp: the functions that call it create no C++ object with a
// destructor after their setjmp; what must outlive an error (the pixels, the output bytes) is
// owned by the caller.

struct PngContext {
  std::span<const std::uint8_t> in;
  std::size_t at = 0;
  std::vector<std::uint8_t>* out = nullptr;
  char error[256] = "";
};

void pngError(png_structp png, png_const_charp message) {
  auto* ctx = static_cast<PngContext*>(png_get_error_ptr(png));
  std::snprintf(ctx->error, sizeof ctx->error, "%s", message);
  png_longjmp(png, 1);
}

void pngWarning(png_structp, png_const_charp) {}  // e.g. a malformed colour profile: the pixels are fine

void pngRead(png_structp png, png_bytep dst, png_size_t n) {
  auto* ctx = static_cast<PngContext*>(png_get_io_ptr(png));
  if (n > ctx->in.size() - ctx->at) png_error(png, "the data ends inside the image (truncated?)");
  std::memcpy(dst, ctx->in.data() + ctx->at, n);
  ctx->at += n;
}

void pngWrite(png_structp png, png_bytep src, png_size_t n) {
  auto* ctx = static_cast<PngContext*>(png_get_io_ptr(png));
  bool grown = true;
  try {
    ctx->out->insert(ctx->out->end(), src, src + n);
  } catch (const std::bad_alloc&) {
    grown = false;
  }
  if (!grown) png_error(png, "out of memory");
}

void pngFlush(png_structp) {}

/// Decodes into `pixels` with palettes, low bit depths and transparency expanded, colour as
/// BGR(A) and 16-bit samples in host order; or, `to_grey`, as 8-bit grey converted by libpng
/// with OpenCV's weights, as cv::IMREAD_GRAYSCALE does. False (ctx.error says why) on a bad image.
bool decodePng(PngContext& ctx, cv::Mat& pixels, bool to_grey) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &ctx, pngError, pngWarning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_read_fn(png, &ctx, pngRead);
  png_set_user_limits(png, kMaxImageSide, kMaxImageSide);
  png_read_info(png, info);
  png_uint_32 w = 0, h = 0;
  int depth = 0, type = 0;
  png_get_IHDR(png, info, &w, &h, &depth, &type, nullptr, nullptr, nullptr);
  if (std::uint64_t(w) * h > kMaxImagePixels) png_error(png, "implausibly large image");
  if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (type == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (to_grey) {
    png_set_strip_16(png);
    png_set_strip_alpha(png);
    if (type & PNG_COLOR_MASK_COLOR) png_set_rgb_to_gray(png, PNG_ERROR_ACTION_NONE, 0.299, 0.587);
  } else {
    // As OpenCV: a transparent colour makes a colour image BGRA; a grey one stays grey.
    if ((type & PNG_COLOR_MASK_COLOR) && png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
    if (type == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(png);
    png_set_bgr(png);
    if (depth == 16 && std::endian::native == std::endian::little) png_set_swap(png);
  }
  const int passes = png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const int channels = png_get_channels(png, info);
  pixels.create(int(h), int(w), CV_MAKETYPE(png_get_bit_depth(png, info) == 16 ? CV_16U : CV_8U, channels));
  for (int pass = 0; pass < passes; ++pass) {
    for (int r = 0; r < pixels.rows; ++r) png_read_row(png, pixels.ptr(r), nullptr);
  }
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

bool encodePngInto(PngContext& ctx, const cv::Mat& img) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &ctx, pngError, pngWarning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, &ctx, pngWrite, pngFlush);
  const int type = img.channels() == 1 ? PNG_COLOR_TYPE_GRAY : img.channels() == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_RGB_ALPHA;
  png_set_IHDR(png, info, png_uint_32(img.cols), png_uint_32(img.rows), img.depth() == CV_16U ? 16 : 8, type,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 3);
  png_write_info(png, info);
  png_set_bgr(png);
  if (img.depth() == CV_16U && std::endian::native == std::endian::little) png_set_swap(png);
  for (int r = 0; r < img.rows; ++r) png_write_row(png, img.ptr(r));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

// ---- JPEG (libjpeg-turbo) ------------------------------------------------------------------

cv::Mat decodeJpeg(std::span<const std::uint8_t> bytes, ImageMode mode) {
  const std::unique_ptr<void, int (*)(tjhandle)> tj(tjInitDecompress(), tjDestroy);
  if (!tj) throw std::runtime_error("JPEG: cannot start the decoder");
  int w = 0, h = 0, subsampling = 0, colourspace = 0;
  auto* data = const_cast<unsigned char*>(bytes.data());  // TurboJPEG 2.1 takes non-const input it does not write
  if (tjDecompressHeader3(tj.get(), data, static_cast<unsigned long>(bytes.size()), &w, &h, &subsampling, &colourspace) != 0) {
    throw std::runtime_error(std::string("JPEG: ") + tjGetErrorStr2(tj.get()));
  }
  checkSize(std::uint64_t(w), std::uint64_t(h), "JPEG");
  const bool grey = mode == ImageMode::grey || (mode == ImageMode::unchanged && colourspace == TJCS_GRAY);
  cv::Mat img(h, w, grey ? CV_8UC1 : CV_8UC3);
  if (tjDecompress2(tj.get(), data, static_cast<unsigned long>(bytes.size()), img.data, w, 0, h, grey ? TJPF_GRAY : TJPF_BGR,
                    0) != 0 &&
      tjGetErrorCode(tj.get()) == TJERR_FATAL) {
    throw std::runtime_error(std::string("JPEG: ") + tjGetErrorStr2(tj.get()));
  }
  return img;
}

/// 16-bit samples to their high byte, as OpenCV's readers strip them.
cv::Mat toEightBit(const cv::Mat& img) {
  if (img.depth() == CV_8U) return img;
  cv::Mat out(img.size(), CV_MAKETYPE(CV_8U, img.channels()));
  for (int r = 0; r < img.rows; ++r) {
    const auto* src = img.ptr<std::uint16_t>(r);
    auto* dst = out.ptr<std::uint8_t>(r);
    for (int i = 0; i < img.cols * img.channels(); ++i) dst[i] = static_cast<std::uint8_t>(src[i] >> 8);
  }
  return out;
}

cv::Mat inMode(cv::Mat img, ImageMode mode) {
  if (mode == ImageMode::unchanged) return img;
  img = toEightBit(img);
  const int c = img.channels();
  if (mode == ImageMode::grey) return c == 1 ? img : greyOf(img);
  return c == 3 ? img : bgrOf(img);
}

bool isPng(std::span<const std::uint8_t> b) { return b.size() >= 8 && png_sig_cmp(b.data(), 0, 8) == 0; }
bool isJpeg(std::span<const std::uint8_t> b) { return b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF; }

}  // namespace

namespace {

/// decodePng, or std::runtime_error with libpng's message.
cv::Mat decodePngOrThrow(std::span<const std::uint8_t> bytes, bool to_grey) {
  PngContext ctx;
  ctx.in = bytes;
  cv::Mat pixels;
  if (!decodePng(ctx, pixels, to_grey)) throw std::runtime_error(std::string("PNG: ") + (ctx.error[0] ? ctx.error : "cannot decode"));
  return pixels;
}

}  // namespace

cv::Mat detail::decodePngWithLibpng(std::span<const std::uint8_t> bytes) {
  if (!isPng(bytes)) throw std::runtime_error("PNG: no PNG signature");
  return decodePngOrThrow(bytes, false);
}

namespace {

/// decodeImage, into `out` where the fast path can write it in place.
void decodeInto(std::span<const std::uint8_t> bytes, ImageMode mode, cv::Mat& out) {
  if (isJpeg(bytes)) {
    out = decodeJpeg(bytes, mode);
    return;
  }
  if (!isPng(bytes)) throw std::runtime_error("not a PNG or JPEG image (the formats rangemap reads)");
  // libpng converts colour to grey itself (with OpenCV's weights), so grey reads take its path.
  if (mode != ImageMode::grey && detail::decodePngFast(bytes, out)) {
    out = inMode(std::move(out), mode);
    return;
  }
  out = inMode(decodePngOrThrow(bytes, mode == ImageMode::grey), mode);
}

}  // namespace

cv::Mat decodeImage(std::span<const std::uint8_t> bytes, ImageMode mode) {
  cv::Mat pixels;
  decodeInto(bytes, mode, pixels);
  return pixels;
}

void readImageFile(const std::string& path, ImageMode mode, cv::Mat& out) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw FileError(path, "missing or unreadable image file");
  const std::streamoff size = in.tellg();
  if (size < 0 || std::uint64_t(size) > kMaxImagePixels * 8) throw FileError(path, "not a plausible image file size");
  // Kept per thread, as the decoder's own buffers are (PngFastPath.cpp), up to a size.
  thread_local std::vector<std::uint8_t> bytes;
  constexpr std::size_t kKeptBytes = std::size_t{16} << 20;
  if (bytes.capacity() > kKeptBytes) std::vector<std::uint8_t>().swap(bytes);
  bytes.resize(static_cast<std::size_t>(size));
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), size)) throw FileError(path, "cannot read the image file");
  try {
    decodeInto(bytes, mode, out);
  } catch (const std::runtime_error& e) {
    throw FileError(path, e.what());
  }
}

cv::Mat readImageFile(const std::string& path, ImageMode mode) {
  cv::Mat pixels;
  readImageFile(path, mode, pixels);
  return pixels;
}

std::vector<std::uint8_t> encodePng(const cv::Mat& image) {
  const int t = image.type();
  if (t != CV_8UC1 && t != CV_8UC3 && t != CV_8UC4 && t != CV_16UC1) {
    throw std::invalid_argument("encodePng: only 8-bit grey, BGR, BGRA and 16-bit grey images are written");
  }
  checkSize(std::uint64_t(image.cols), std::uint64_t(image.rows), "PNG");
  std::vector<std::uint8_t> out;
  PngContext ctx;
  ctx.out = &out;
  if (!encodePngInto(ctx, image)) throw std::runtime_error(std::string("PNG: ") + (ctx.error[0] ? ctx.error : "cannot encode"));
  return out;
}

}  // namespace rangemap
