#pragma once

#include <rangemap/maps/VoxelMap.h>

#include <string>

namespace rangemap::io {

/// A voxel map as OpenVDB's sparse-volume file (.vdb), losslessly: grids "log_odds" (float, one
/// active voxel per known voxel), "hit_count" (float holding whole numbers, active where a voxel
/// has hits) and, when the map holds colour, "colour" (Vec3s of 0–255, active where a voxel's
/// block has colours). Float and Vec3s only, the grid types OpenVDB's Python module reads. Index
/// (i, j, k) is the voxel of that VoxelIndex; the grid transform places it at its centre, map
/// origin + (index + ½)·resolution, in double precision. Metadata on "log_odds": the format
/// version, resolution, map origin, the occupancy options and the insertion options
/// (discretize, colour, insertion). Atomic; throws FileError. OpenVDB itself is loaded on the
/// first .vdb read or written, from the module librangemap_vdb.so (RANGEMAP_VDB_MODULE names it
/// where it was moved); a module that cannot be loaded is a FileError naming `path`.
void writeVdb(const VoxelMap& map, const std::string& path);

/// Reads a .vdb that writeVdb wrote into the same map, bit for bit: same voxels, log-odds, hit
/// counts, colours, origin and options (`threads` is the caller's). OpenVDB's reader trusts its
/// input and aborts on damaged files, so it runs in a child process under a memory limit and a
/// time limit, and hands the voxels back through a pipe, where they are checked again. A file
/// that is damaged, not a .vdb, or a .vdb of other grids is a FileError naming the file (with
/// the byte offset where the check in front of OpenVDB finds the damage), never a crash.
VoxelMap readVdb(const std::string& path, int threads = 0);

}  // namespace rangemap::io
