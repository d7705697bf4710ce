#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/FileError.h>

#include <zlib.h>

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace rangemap {
namespace {

std::string temporaryPathFor(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  return path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
}

/// Writes `bytes`, which start at byte `offset` of the file (for the error's place).
void writeAll(int fd, std::span<const std::uint8_t> bytes, const std::string& tmp, std::size_t offset) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t w = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) throw FileError(tmp, std::string("write failed: ") + std::strerror(errno), offset + done);
    done += static_cast<std::size_t>(w);
  }
}

}  // namespace

void writeFileAtomically(const std::string& path, std::span<const std::uint8_t> bytes) {
  writeFileAtomically(path, {bytes});
}

void writeFileAtomically(const std::string& path, std::initializer_list<std::span<const std::uint8_t>> pieces) {
  const std::string tmp = temporaryPathFor(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw FileError(path, std::string("cannot create temporary file: ") + std::strerror(errno));
  }
  try {
    std::size_t offset = 0;
    for (const std::span<const std::uint8_t> piece : pieces) {
      writeAll(fd, piece, tmp, offset);
      offset += piece.size();
    }
    if (::fsync(fd) != 0) throw FileError(tmp, std::string("fsync: ") + std::strerror(errno));
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  ::close(fd);
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    ::unlink(tmp.c_str());
    throw FileError(path, "cannot rename temporary file into place: " + ec.message());
  }
}

void writeFileAtomicallyWith(const std::string& path, const std::function<void(const std::string&)>& write) {
  const std::string tmp = temporaryPathFor(path);
  try {
    write(tmp);
  } catch (...) {
    ::unlink(tmp.c_str());
    throw;
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(tmp, ec)) {
    throw FileError(path, "the writer created no file");
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    ::unlink(tmp.c_str());
    throw FileError(path, "cannot rename temporary file into place: " + ec.message());
  }
}

std::vector<std::uint8_t> gzipCompress(std::span<const std::uint8_t> bytes, int level) {
  z_stream zs{};
  // windowBits 15 + 16 selects the gzip wrapper instead of zlib's.
  if (deflateInit2(&zs, level, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
    throw std::runtime_error("gzipCompress: deflateInit2 failed");
  }
  std::vector<std::uint8_t> out(deflateBound(&zs, static_cast<uLong>(bytes.size())) + 32);
  zs.next_in = const_cast<Bytef*>(bytes.data());
  zs.avail_in = static_cast<uInt>(bytes.size());
  zs.next_out = out.data();
  zs.avail_out = static_cast<uInt>(out.size());
  const int r = deflate(&zs, Z_FINISH);
  const std::size_t produced = zs.total_out;
  deflateEnd(&zs);
  if (r != Z_STREAM_END) throw std::runtime_error("gzipCompress: deflate did not finish");
  out.resize(produced);
  return out;
}

}  // namespace rangemap
