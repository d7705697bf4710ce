#include "OutputCommit.h"

#include <rangemap/files/FileError.h>

#include <csignal>
#include <filesystem>
#include <unistd.h>

namespace rangemap::app {

std::string OutputCommit::temporaryFor(const std::string& out) {
  const std::string tmp = out + ".map-build-" + std::to_string(::getpid()) + ".tmp";
  pending_.push_back({tmp, out});
  return tmp;
}

void OutputCommit::namingOutputs(const std::function<void()>& write) const {
  try {
    write();
  } catch (const FileError& e) {
    for (const auto& [tmp, out] : pending_) {
      if (e.path().compare(0, tmp.size(), tmp) != 0) continue;
      const std::string rest = e.path().substr(tmp.size());
      throw FileError(rest.starts_with('/') ? out + rest : out, e.reason(), e.offset(), e.line());
    }
    throw;
  }
}

void OutputCommit::commit() {
  sigset_t block, old;
  sigemptyset(&block);
  sigaddset(&block, SIGINT);
  sigaddset(&block, SIGTERM);
  sigprocmask(SIG_BLOCK, &block, &old);
  for (const auto& [tmp, out] : pending_) {
    std::error_code ec;
    // A folder output (a map set) cannot be renamed over an old one: that one is moved aside first.
    const std::string aside = out + ".map-build-old";
    const bool folder = std::filesystem::is_directory(out);
    if (folder) std::filesystem::rename(out, aside, ec);
    if (!ec) std::filesystem::rename(tmp, out, ec);
    if (folder) {
      std::error_code ignored;
      if (ec) std::filesystem::rename(aside, out, ignored);
      std::filesystem::remove_all(aside, ignored);
    }
    if (ec) {
      sigprocmask(SIG_SETMASK, &old, nullptr);
      throw FileError(out, "cannot move the finished map into place: " + ec.message());
    }
  }
  pending_.clear();
  sigprocmask(SIG_SETMASK, &old, nullptr);
}

OutputCommit::~OutputCommit() {
  for (const auto& [tmp, out] : pending_) {
    std::error_code ec;
    std::filesystem::remove_all(tmp, ec);
  }
}

}  // namespace rangemap::app
