#pragma once

#include <rangemap/files/CompressedInputFile.h>
#include <rangemap/files/FileError.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace rangemap::io::detail {

/// The header of a framed MRPT object (mrpt-reference §1.2).
struct ObjectHeader {
  std::string name;      ///< as stored
  std::string bare;      ///< namespace stripped and aliases resolved (CMatrix → CMatrixF, …)
  std::uint8_t version;
  bool is_null;          ///< "nullptr" (no version, no payload; its end marker read with the header)
  std::uint64_t offset;  ///< of the header's first byte in the decompressed stream
  /// Pre-0.5.5 framing (mrpt-reference-2 §8.1): a u32 name length, the name, an i32 version,
  /// and no end marker after the payload. MRPT tells the two apart object by object.
  bool legacy = false;
};

/// Reads MRPT's CArchive encoding: little-endian primitives, length-prefixed strings and
/// vectors, framed objects. Every error is a FileError naming the file and the byte offset;
/// lengths are checked against sane limits before anything is allocated.
class MrptArchive {
 public:
  explicit MrptArchive(CompressedInputFile& in) : in_(in) {}

  template <class T>
  T read(const char* what) {
    return in_.readValue<T>(what);
  }
  bool readBool(const char* what) { return in_.readValue<std::uint8_t>(what) != 0; }
  std::string readString(const char* what, std::uint32_t max_length = 1u << 20);
  template <class T>
  void readArray(std::vector<T>& out, std::uint64_t count, const char* what) {
    in_.readArray(out, count, what);
  }
  void readBytes(void* dst, std::size_t n, const char* what) { in_.readExact(dst, n, what); }
  void skipBytes(std::uint64_t n, const char* what);
  /// Reads up to n bytes (fewer only at the end of the stream) and returns how many.
  std::size_t readUpTo(void* dst, std::size_t n) { return in_.read(dst, n); }
  /// Gives the last n bytes read back to the stream (after a look-ahead).
  void unread(const void* src, std::size_t n) { in_.unread(src, n); }

  /// The next object header; nothing when the stream ends exactly here (a clean end of file).
  std::optional<ObjectHeader> readHeaderOrEnd();
  /// The next object header; the end of the stream here is an error.
  ObjectHeader readHeader(const char* what);
  /// A header that must be of class `bare` (one of `alt`); throws otherwise.
  ObjectHeader expectHeader(std::initializer_list<const char*> bare_names, const char* what);
  /// The 0x88 end-of-object marker of `cls` (nothing for a legacy-framed object).
  void readEndMarker(const ObjectHeader& cls);

  /// "<class>: unsupported version <v>" at the object's header.
  [[noreturn]] void failUnsupportedVersion(const ObjectHeader& h) const {
    fail(h.name + ": unsupported version " + std::to_string(h.version), h.offset);
  }
  [[noreturn]] void fail(const std::string& what, std::optional<std::uint64_t> at = {}) const {
    throw FileError(in_.path(), what, at ? at : std::optional<std::uint64_t>(in_.offset()));
  }
  std::uint64_t offset() const { return in_.offset(); }
  const std::string& path() const { return in_.path(); }

 private:
  CompressedInputFile& in_;
};

/// "mrpt::obs::CSensoryFrame" → "CSensoryFrame", then MRPT's registered aliases.
std::string bareClassName(const std::string& name);

}  // namespace rangemap::io::detail
