#include <rangemap/files/FileError.h>

#include <utility>

namespace rangemap {
namespace {

std::string describe(const std::string& path, const std::string& what,
                     std::optional<std::uint64_t> offset, std::optional<std::uint64_t> line) {
  std::string msg;
  msg.reserve(path.size() + what.size() + 48);
  msg.append(path);
  if (line) msg.append(":").append(std::to_string(*line));
  if (offset) msg.append(" (byte ").append(std::to_string(*offset)).append(")");
  msg.append(": ").append(what);
  return msg;
}

}  // namespace

FileError::FileError(std::string path, std::string what, std::optional<std::uint64_t> offset,
                     std::optional<std::uint64_t> line)
    : std::runtime_error(describe(path, what, offset, line)),
      path_(std::move(path)),
      reason_(std::move(what)),
      offset_(offset),
      line_(line) {}

}  // namespace rangemap
