#include <rangemap/files/CompressedInputFile.h>
#include <rangemap/files/FileError.h>

#include <zlib.h>
#include <zstd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace rangemap {
namespace {

Compression compressionFromMagic(const unsigned char* m, std::size_t n) {
  if (n >= 2 && m[0] == 0x1f && m[1] == 0x8b) return Compression::gzip;
  if (n >= 4 && m[0] == 0x28 && m[1] == 0xb5 && m[2] == 0x2f && m[3] == 0xfd) {
    return Compression::zstd;
  }
  return Compression::plain;
}

}  // namespace

struct CompressedInputFile::Impl {
  std::FILE* raw = nullptr;  // plain and zstd
  gzFile gz = nullptr;       // gzip
  ZSTD_DStream* zstd = nullptr;
  std::vector<unsigned char> zin;
  ZSTD_inBuffer zin_view{nullptr, 0, 0};
  bool eof = false;
  std::vector<unsigned char> unread;  // bytes handed back by unread(), next byte last

  ~Impl() {
    if (raw) std::fclose(raw);
    if (gz) gzclose(gz);
    if (zstd) ZSTD_freeDStream(zstd);
  }
};

std::string readAllBytes(const std::string& path) {
  CompressedInputFile in(path);
  constexpr std::size_t kChunk = std::size_t{1} << 20;  // grown as read: a corrupt stream cannot claim memory
  std::string bytes;
  std::size_t got = 0;
  do {
    bytes.resize(got + kChunk);
    got += in.read(bytes.data() + got, kChunk);
  } while (got == bytes.size());
  bytes.resize(got);
  return bytes;
}

Compression detectCompression(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw FileError(path, std::string("cannot open: ") + std::strerror(errno));
  std::array<unsigned char, 4> magic{};
  const std::size_t n = std::fread(magic.data(), 1, magic.size(), f);
  std::fclose(f);
  return compressionFromMagic(magic.data(), n);
}

CompressedInputFile::CompressedInputFile(const std::string& path)
    : impl_(std::make_unique<Impl>()), path_(path), compression_(detectCompression(path)) {
  if (compression_ == Compression::gzip) {
    impl_->gz = gzopen(path.c_str(), "rb");
    if (!impl_->gz) throw FileError(path, "cannot open gzip stream");
    gzbuffer(impl_->gz, 1 << 17);
    return;
  }
  impl_->raw = std::fopen(path.c_str(), "rb");
  if (!impl_->raw) throw FileError(path, std::string("cannot open: ") + std::strerror(errno));
  if (compression_ == Compression::zstd) {
    impl_->zstd = ZSTD_createDStream();
    ZSTD_initDStream(impl_->zstd);
    impl_->zin.resize(ZSTD_DStreamInSize());
  }
}

CompressedInputFile::~CompressedInputFile() = default;

std::size_t CompressedInputFile::read(void* dst, std::size_t n) {
  auto* out = static_cast<unsigned char*>(dst);
  std::size_t given = 0;
  auto& back = impl_->unread;
  while (given < n && !back.empty()) {
    out[given++] = back.back();
    back.pop_back();
  }
  offset_ += given;
  return given + readStream(out + given, n - given);
}

void CompressedInputFile::unread(const void* src, std::size_t n) {
  if (n > offset_) throw FileError(path_, "unread before the start of the stream", offset_);
  const auto* bytes = static_cast<const unsigned char*>(src);
  for (std::size_t i = n; i-- > 0;) impl_->unread.push_back(bytes[i]);
  offset_ -= n;
}

std::size_t CompressedInputFile::readStream(void* dst, std::size_t n) {
  if (n == 0 || impl_->eof) return 0;
  std::size_t got = 0;
  switch (compression_) {
    case Compression::plain:
      got = std::fread(dst, 1, n, impl_->raw);
      break;
    case Compression::gzip: {
      auto* out = static_cast<unsigned char*>(dst);
      while (got < n) {
        const unsigned want = static_cast<unsigned>(std::min<std::size_t>(n - got, 1u << 30));
        const int r = gzread(impl_->gz, out + got, want);
        if (r < 0) {
          int err = 0;
          const char* msg = gzerror(impl_->gz, &err);
          throw FileError(path_, std::string("corrupt gzip stream: ") + msg, offset_ + got);
        }
        if (r == 0) break;
        got += static_cast<std::size_t>(r);
      }
      break;
    }
    case Compression::zstd: {
      ZSTD_outBuffer out{dst, n, 0};
      while (out.pos < n) {
        if (impl_->zin_view.pos == impl_->zin_view.size) {
          const std::size_t r = std::fread(impl_->zin.data(), 1, impl_->zin.size(), impl_->raw);
          if (r == 0) break;
          impl_->zin_view = ZSTD_inBuffer{impl_->zin.data(), r, 0};
        }
        const std::size_t ret = ZSTD_decompressStream(impl_->zstd, &out, &impl_->zin_view);
        if (ZSTD_isError(ret)) {
          throw FileError(path_, std::string("corrupt zstd stream: ") + ZSTD_getErrorName(ret),
                          offset_ + out.pos);
        }
      }
      got = out.pos;
      break;
    }
  }
  if (got < n) impl_->eof = true;
  offset_ += got;
  return got;
}

void CompressedInputFile::readExact(void* dst, std::size_t n, const char* what) {
  const std::uint64_t start = offset_;
  const std::size_t got = read(dst, n);
  if (got != n) {
    throw FileError(path_,
                    std::string("truncated: end of data after ") + std::to_string(got) + " of " +
                        std::to_string(n) + " bytes of " + what,
                    start);
  }
}

bool CompressedInputFile::eof() const { return impl_->eof && impl_->unread.empty(); }

}  // namespace rangemap
