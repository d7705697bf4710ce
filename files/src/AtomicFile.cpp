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
  AtomicFileWriter file(path, 0);  // no buffer: each piece is written as it is
  for (const std::span<const std::uint8_t> piece : pieces) file.write(piece.data(), piece.size());
  file.commit();
}

AtomicFileWriter::AtomicFileWriter(std::string path, std::size_t buffer_bytes)
    : path_(std::move(path)), temporary_(temporaryPathFor(path_)), capacity_(buffer_bytes), buffer_(new char[buffer_bytes]) {
  fd_ = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd_ < 0) throw FileError(path_, std::string("cannot create temporary file: ") + std::strerror(errno));
}

AtomicFileWriter::~AtomicFileWriter() {
  if (fd_ < 0) return;  // committed
  ::close(fd_);
  ::unlink(temporary_.c_str());
}

void AtomicFileWriter::flush() {
  writeAll(fd_, std::span(reinterpret_cast<const std::uint8_t*>(buffer_.get()), used_), temporary_, written_);
  written_ += used_;
  used_ = 0;
}

void AtomicFileWriter::writeThrough(const void* bytes, std::size_t n) {
  flush();
  if (n <= capacity_) {
    std::memcpy(buffer_.get(), bytes, n);
    used_ = n;
    return;
  }
  writeAll(fd_, std::span(static_cast<const std::uint8_t*>(bytes), n), temporary_, written_);
  written_ += n;
}

void AtomicFileWriter::commit() {
  flush();
  if (::fsync(fd_) != 0) throw FileError(temporary_, std::string("fsync: ") + std::strerror(errno));
  ::close(fd_);
  fd_ = -1;
  std::error_code ec;
  std::filesystem::rename(temporary_, path_, ec);
  if (ec) {
    ::unlink(temporary_.c_str());
    throw FileError(path_, "cannot rename temporary file into place: " + ec.message());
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
