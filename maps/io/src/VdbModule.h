#pragma once

#include "VdbVoxelStream.h"

#include <rangemap/core/RGB8.h>

#include <array>
#include <cstdint>
#include <span>
#include <string>

// OpenVDB's half of .vdb files lives in a module of its own (librangemap_vdb.so), loaded on the
// first .vdb read or written: linked into every program, OpenVDB's 60 thousand relocations are
// resolved at each process's start-up, whether it touches a .vdb or not. This is the interface between the two halves: plain types,
// no rangemap code on the module's side, so the module links OpenVDB alone.

namespace rangemap::io::detail {

/// A voxel map's block as the module reads it: offsets x | y << 3 | z << 6 from `first`.
struct VdbBlockView {
  std::array<int, 3> first;
  const float* log_odds;              // null: the log-odds are palette[code i]
  const std::uint8_t* codes;         // voxel i's code at bit i·code_bits; null when code_bits is 0
  int code_bits;
  const float* palette;
  const std::uint64_t* known;        // 8 words
  const std::uint16_t* hit_counts;   // null: no hits in the block
  const RGB8* colours;               // null: no colour in the block
};

struct VdbModuleApi {
  int version;
  /// OpenVDB's type registry, and what its reader loads on first use, set up once.
  void (*initialize)();
  /// The bytes of a .vdb of these blocks (with a "colour" grid when `colour`); false with
  /// `error` set when OpenVDB fails.
  bool (*write)(const VdbMapHeader& header, std::span<const VdbBlockView> blocks, bool colour, std::string& bytes,
                std::string& error);
  /// Reads a .vdb's bytes into `sink`; false with `error` set on anything OpenVDB or the checks
  /// of the grids refuse. Serial: it runs in a forked child, where TBB's workers do not exist.
  bool (*read)(const std::string& bytes, VdbRecordSink& sink, std::string& error);
};

inline constexpr int kVdbModuleVersion = 2;

/// The module's one exported symbol.
inline constexpr const char* kVdbModuleEntry = "rangemap_vdb_module";
using VdbModuleEntry = const VdbModuleApi* (*)();

/// The loaded module; throws FileError naming `path` (the .vdb at hand) when it cannot be found
/// or loaded. Looks in $RANGEMAP_VDB_MODULE, beside the program or library that holds this
/// code (and in its ../lib/rangemap), in the build tree and in the install prefix.
const VdbModuleApi& vdbModule(const std::string& path);

}  // namespace rangemap::io::detail
