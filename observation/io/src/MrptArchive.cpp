#include "MrptArchive.h"

#include <algorithm>

namespace rangemap::io::detail {

std::string bareClassName(const std::string& name) {
  const auto colons = name.rfind("::");
  std::string bare = colons == std::string::npos ? name : name.substr(colons + 2);
  if (bare == "CMatrix") return "CMatrixF";
  if (bare == "CMRPTImage") return "CImage";
  if (bare == "CSensorialFrame") return "CSensoryFrame";
  if (bare == "CSensFrameProbSequence") return "CSimpleMap";
  return bare;
}

std::string MrptArchive::readString(const char* what, std::uint32_t max_length) {
  const std::uint64_t at = in_.offset();
  const auto n = in_.readValue<std::uint32_t>(what);
  if (n > max_length) fail(std::string(what) + ": string length " + std::to_string(n) + " is not plausible", at);
  std::string s(n, '\0');
  in_.readExact(s.data(), n, what);
  return s;
}

void MrptArchive::skipBytes(std::uint64_t n, const char* what) {
  char buf[4096];
  while (n > 0) {
    const std::size_t m = static_cast<std::size_t>(std::min<std::uint64_t>(n, sizeof buf));
    in_.readExact(buf, m, what);
    n -= m;
  }
}

namespace {

bool isClassNameChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == ':' || c == '_'; }

}  // namespace

std::optional<ObjectHeader> MrptArchive::readHeaderOrEnd() {
  const std::uint64_t at = in_.offset();
  std::uint8_t first = 0;
  if (in_.read(&first, 1) == 0) return std::nullopt;
  ObjectHeader h;
  h.offset = at;
  h.legacy = (first & 0x80) == 0;
  std::size_t length = first & 0x7F;
  if (h.legacy) {
    // A u32 length whose three high bytes are zero (names are shorter than 128).
    std::uint8_t high[3];
    in_.readExact(high, 3, "legacy class name length");
    if (high[0] != 0 || high[1] != 0 || high[2] != 0) {
      fail("not an MRPT object here (neither framing fits): corrupt data, or not a rawlog", at);
    }
  }
  if (length == 0 || length > 120) fail("class name length " + std::to_string(length) + " is not valid", at);
  h.name.resize(length);
  in_.readExact(h.name.data(), length, "class name");
  if (!std::all_of(h.name.begin(), h.name.end(), isClassNameChar)) {
    fail("class name is not printable: the data is corrupt", at);
  }
  h.is_null = !h.legacy && h.name == "nullptr";
  if (h.legacy) {
    const auto version = in_.readValue<std::int32_t>("legacy serialization version");
    if (version < 0 || version > 254) fail("serialization version " + std::to_string(version) + " is not valid", at);
    h.version = static_cast<std::uint8_t>(version);
  } else {
    h.version = h.is_null ? 0 : in_.readValue<std::uint8_t>("serialization version");
  }
  if (h.is_null && in_.readValue<std::uint8_t>("null object's end marker") != 0x88) {
    fail("a null object without its end marker 0x88", at);
  }
  h.bare = bareClassName(h.name);
  return h;
}

ObjectHeader MrptArchive::readHeader(const char* what) {
  auto h = readHeaderOrEnd();
  if (!h) fail(std::string("truncated: end of data where ") + what + " should start");
  return *h;
}

ObjectHeader MrptArchive::expectHeader(std::initializer_list<const char*> bare_names, const char* what) {
  ObjectHeader h = readHeader(what);
  for (const char* n : bare_names) {
    if (h.bare == n) return h;
  }
  fail(std::string("expected ") + what + ", found class '" + h.name + "'", h.offset);
}

void MrptArchive::readEndMarker(const ObjectHeader& cls) {
  if (cls.legacy || cls.is_null) return;  // read with the header, or none
  const std::uint64_t at = in_.offset();
  const auto marker = in_.readValue<std::uint8_t>("end-of-object marker");
  if (marker != 0x88) {
    fail("end-of-object marker 0x88 missing after " + cls.name + " v" + std::to_string(cls.version) +
             " (started at byte " + std::to_string(cls.offset) + "): corrupt data or an unsupported layout",
         at);
  }
}

}  // namespace rangemap::io::detail
