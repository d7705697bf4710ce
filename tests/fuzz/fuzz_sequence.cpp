// libFuzzer target: the text and binary files of a TUM RGB-D folder (depth.txt, rgb.txt) and of
// a KITTI odometry sequence (calib.txt, times.txt, a velodyne .bin scan), and the external
// storage files of an observation (points .bin/.txt, range .bin), and an OctoMap scan graph or
// plain-text scan log (each node also put in the world frame as graph2tree puts it). The first input byte picks
// the file, the rest is its content; whatever it holds, the reader gives frames or a FileError
// naming the file, never a crash or another exception.
#include "FuzzInput.h"

#include <rangemap/files/FileError.h>
#include <rangemap/observation/Observation3DRangeScan.h>
#include <rangemap/observation/io/KittiSequence.h>
#include <rangemap/observation/io/ScanGraphReader.h>
#include <rangemap/observation/io/ScanLogReader.h>
#include <rangemap/observation/io/TumRgbdFolder.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;

namespace {

const fs::path& scratch() {
  static const fs::path dir = fs::path(rangemap::fuzz::scratchPath() + "-dir");
  return dir;
}

void writeFile(const fs::path& path, const std::uint8_t* data, std::size_t size) {
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

/// A TUM folder whose depth.txt (which = 0) or rgb.txt (which = 1) is the input; the other lists
/// one frame whose PNG is missing.
void tumFolder(int which, const std::uint8_t* data, std::size_t size) {
  const fs::path dir = scratch() / "rgbd_dataset_freiburg1_fuzz";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string one = "1305031229.5 missing.png\n";
  writeFile(dir / "depth.txt", which == 0 ? data : reinterpret_cast<const std::uint8_t*>(one.data()), which == 0 ? size : one.size());
  writeFile(dir / "rgb.txt", which == 1 ? data : reinterpret_cast<const std::uint8_t*>(one.data()), which == 1 ? size : one.size());
  const rangemap::io::TumRgbdFolder folder(dir.string());
  for (std::size_t i = 0; i < folder.size() && i < 3; ++i) {
    try {
      (void)folder.load(i);
    } catch (const rangemap::FileError&) {
    }
  }
}

/// A KITTI sequence whose calib.txt (which = 2), times.txt (3) or only scan (4) is the input.
void kittiSequence(int which, const std::uint8_t* data, std::size_t size) {
  const fs::path dir = scratch() / "kitti";
  fs::remove_all(dir);
  fs::create_directories(dir / "velodyne");
  const std::string calib = "Tr: 1 0 0 0 0 1 0 0 0 0 1 0\n", times = "0.0\n";
  const float point[4] = {1, 2, 3, 0.5f};
  writeFile(dir / "calib.txt", which == 2 ? data : reinterpret_cast<const std::uint8_t*>(calib.data()), which == 2 ? size : calib.size());
  writeFile(dir / "times.txt", which == 3 ? data : reinterpret_cast<const std::uint8_t*>(times.data()), which == 3 ? size : times.size());
  writeFile(dir / "velodyne" / "000000.bin", which == 4 ? data : reinterpret_cast<const std::uint8_t*>(point), which == 4 ? size : sizeof point);
  const rangemap::io::KittiSequence sequence(dir.string());
  for (std::size_t i = 0; i < sequence.size() && i < 3; ++i) (void)sequence.load(i);
}

/// An observation whose external points (.bin: 5, .txt: 6) or range image file (MRPT 2.x
/// units: 7, MRPT 1.x float matrix: 8) is the input.
void externalStorage(int which, const std::uint8_t* data, std::size_t size) {
  fs::create_directories(scratch());
  const char* name = which == 5 ? "points.bin" : which == 6 ? "points.txt" : "range.bin";
  const auto encoding = which == 8 ? rangemap::RangeFileEncoding::legacy_float_matrix : rangemap::RangeFileEncoding::units_uint16;
  writeFile(scratch() / name, data, size);
  rangemap::Observation3DRangeScan obs;
  obs.setExternalStorageBaseDir(scratch().string());
  if (which >= 7) {
    obs.hasRangeImage = true;
    obs.rangeImage_setExternalStorage(name, encoding);
  } else {
    obs.hasPoints3D = true;
    obs.points3D_setExternalStorage(name);
  }
  obs.load();
}

/// An OctoMap scan graph (which = 9), every node read and transformed.
void scanGraph(const std::uint8_t* data, std::size_t size) {
  rangemap::io::ScanGraphReader reader(rangemap::fuzz::writeInput(data, size));
  while (auto node = reader.next()) (void)rangemap::io::toWorldFrameAsGraph2tree(*node);
}

/// An OctoMap plain-text scan log (which = 10), every node read and transformed.
void scanLog(const std::uint8_t* data, std::size_t size) {
  rangemap::io::ScanLogReader reader(rangemap::fuzz::writeInput(data, size));
  while (auto node = reader.next()) (void)rangemap::io::toWorldFrameAsGraph2tree(*node);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const int which = data[0] % 11;
  try {
    if (which <= 1) {
      tumFolder(which, data + 1, size - 1);
    } else if (which <= 4) {
      kittiSequence(which, data + 1, size - 1);
    } else if (which <= 8) {
      externalStorage(which, data + 1, size - 1);
    } else if (which == 9) {
      scanGraph(data + 1, size - 1);
    } else {
      scanLog(data + 1, size - 1);
    }
  } catch (const rangemap::FileError&) {
  }
  return 0;
}
