#pragma once

#include <cstdint>
#include <functional>
#include <initializer_list>
#include <span>
#include <string>
#include <vector>

namespace rangemap {

/// Writes `bytes` to `path` atomically: into a temporary file in the same folder, flushed, then
/// renamed over `path`. A failure (or a crash) leaves any existing file at `path` untouched.
/// Throws FileError naming the path if the folder is not writable or the disk is full.
void writeFileAtomically(const std::string& path, std::span<const std::uint8_t> bytes);
/// The same for a file of several pieces in turn (a header and a body held apart, say), without
/// joining them in memory first.
void writeFileAtomically(const std::string& path, std::initializer_list<std::span<const std::uint8_t>> pieces);

/// For writers that can only write to a named file (e.g. PCL's): calls write(temporary) to
/// create a temporary file beside `path`, then renames it over `path`. If write throws or creates
/// nothing, `path` is untouched and the temporary removed; the exception (or a FileError) is
/// rethrown.
void writeFileAtomicallyWith(const std::string& path, const std::function<void(const std::string& temporary)>& write);

/// Compresses bytes into a gzip stream (RFC 1952), as written by MRPT's gzip streams.
std::vector<std::uint8_t> gzipCompress(std::span<const std::uint8_t> bytes, int level = 1);

}  // namespace rangemap
