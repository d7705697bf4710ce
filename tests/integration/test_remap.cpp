// RemappableVoxelMap: after pose corrections and removals the map equals a fresh build with the
// new poses (or without the removed scans), byte for byte on the written .bt and voxel for voxel.
#include <RemapFrames.h>
#include <TestData.h>

#include <rangemap/files/FileError.h>
#include <rangemap/integration/RemappableMap.h>
#include <rangemap/maps/io/OctreeFiles.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <set>
#include <tuple>

using namespace rangemap;

namespace {

using test::RemapFrames;

RemapFrames tumFrames(int n = 10) { return test::tumRemapFrames(n); }

VoxelMapOptions options(double res = 0.05) {
  VoxelMapOptions o;
  o.occupancy.resolution = res;
  return o;
}

using Dump = std::map<std::tuple<int, int, int>, std::pair<float, int>>;

Dump dump(const VoxelMap& map) {
  Dump out;
  map.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel& v) { out[{i.x(), i.y(), i.z()}] = {v.log_odds, v.hit_count}; });
  return out;
}

std::string btBytes(const VoxelMap& map) {
  test::TempDir dir;
  io::writeBt(map, dir.str("map.bt"));
  return test::readFileBytes(dir.str("map.bt"));
}

/// The map of inserting every frame not in `skip`, in order, at `poses`.
VoxelMap freshBuild(const VoxelMapOptions& o, const RemapFrames& f, const std::vector<Pose3D>& poses, const std::set<std::size_t>& skip = {}) {
  VoxelMap map(o);
  for (std::size_t i = 0; i < f.observations.size(); ++i) {
    if (!skip.contains(i)) insertObservationInto(map, *f.observations[i], &poses[i]);
  }
  return map;
}

RemappableVoxelMap remappable(const VoxelMapOptions& o, const RemapFrames& f) {
  RemappableVoxelMap map(o);
  for (std::size_t i = 0; i < f.observations.size(); ++i) map.insert(ScanId(i), *f.observations[i], f.poses[i]);
  return map;
}

void expectSameMap(const VoxelMap& remapped, const VoxelMap& fresh, const std::string& what) {
  EXPECT_TRUE(dump(remapped) == dump(fresh)) << what << ": voxels differ";
  EXPECT_TRUE(btBytes(remapped) == btBytes(fresh)) << what << ": the .bt differs";
  EXPECT_EQ(remapped.blockCount(), fresh.blockCount()) << what;
  EXPECT_EQ(remapped.knownBox().lo, fresh.knownBox().lo) << what;
  EXPECT_EQ(remapped.knownBox().hi, fresh.knownBox().hi) << what;
}

Pose3D corrected(const Pose3D& pose, std::mt19937& random) { return test::loopClosureCorrection(pose, random); }

/// A spill folder apart from the test's TempDir, which btBytes empties on every call.
struct SpillFolder {
  std::filesystem::path path = std::filesystem::temp_directory_path() /
                               ("rangemap-spill-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  SpillFolder() { std::filesystem::remove_all(path); }
  ~SpillFolder() { std::filesystem::remove_all(path); }
};

}  // namespace

TEST(RemappableVoxelMap, PoseUpdatesEqualAFreshBuildWithTheNewPoses) {
  const RemapFrames f = tumFrames();
  RemappableVoxelMap map = remappable(options(), f);
  expectSameMap(map.map(), freshBuild(options(), f, f.poses), "before any update");
  std::vector<Pose3D> poses = f.poses;
  std::mt19937 random(11);
  for (int round = 0; round < 3; ++round) {
    std::map<ScanId, Pose3D> update;
    for (int k = 0; k < 3; ++k) {
      const std::size_t i = std::uniform_int_distribution<std::size_t>(0, poses.size() - 1)(random);
      poses[i] = corrected(poses[i], random);
      update[ScanId(i)] = poses[i];
    }
    const RemapStats stats = map.updatePoses(update);
    EXPECT_GT(stats.blocks_reset, 0u);
    EXPECT_EQ(stats.scans_kept, 10u);
    expectSameMap(map.map(), freshBuild(options(), f, poses), "after round " + std::to_string(round));
    for (const auto& [id, pose] : update) EXPECT_EQ(map.robotPose(id).translation(), pose.translation());
  }
}

TEST(RemappableVoxelMap, RemovalsEqualABuildWithoutTheScans) {
  const RemapFrames f = tumFrames();
  RemappableVoxelMap map = remappable(options(), f);
  std::set<std::size_t> removed;
  for (std::size_t i : {std::size_t(4), std::size_t(0), std::size_t(9)}) {
    map.remove(ScanId(i));
    removed.insert(i);
    expectSameMap(map.map(), freshBuild(options(), f, f.poses, removed), "without scan " + std::to_string(i));
  }
  EXPECT_EQ(map.scanCount(), 7u);
  EXPECT_THROW(map.remove(4), std::out_of_range);
}

TEST(RemappableVoxelMap, ClampedVoxelsComeOutAsAFreshBuildsDo) {
  // The same frame eight times saturates its voxels at the clamping bounds; moving one of them
  // must give what a build with the moved frame gives, not just "one update less".
  const RemapFrames f = test::saturatingRemapFrames();
  RemappableVoxelMap map = remappable(options(), f);
  std::vector<Pose3D> poses = f.poses;
  poses[3] = test::movedSaturatingPose();
  map.updatePoses({{3, poses[3]}});
  expectSameMap(map.map(), freshBuild(options(), f, poses), "a moved frame among saturated voxels");
}

TEST(RemappableVoxelMap, OnlyTheScansThatReachTheChangeAreReplayed) {
  // Two rooms 40 m apart, four frames each: correcting a frame of the second replays only
  // scans of the second.
  RemapFrames f = tumFrames(8);
  for (std::size_t i = 4; i < 8; ++i) f.poses[i] = Pose3D(40, 0, 0, 0, 0, 0) + f.poses[i];
  RemappableVoxelMap map = remappable(options(), f);
  std::vector<Pose3D> poses = f.poses;
  std::mt19937 random(5);
  poses[6] = corrected(poses[6], random);
  const RemapStats stats = map.updatePoses({{6, poses[6]}});
  EXPECT_GE(stats.scans_replayed, 1u);
  EXPECT_LE(stats.scans_replayed, 4u) << "scans of the other room were traced again";
  expectSameMap(map.map(), freshBuild(options(), f, poses), "after correcting one frame of the second room");
}

TEST(RemappableVoxelMap, ColoursComeOutAsAFreshBuildsDo) {
  // Shipped depth frames with a made-up colour image: the fused colours take part in the replay.
  RemapFrames f;
  for (int i = 0; i < 6; ++i) {
    auto obs = std::make_shared<Observation3DRangeScan>(test::tumDepthObservation(i));
    obs->hasIntensityImage = true;
    obs->intensityImage = cv::Mat(480, 640, CV_8UC3);
    for (int r = 0; r < 480; ++r)
      for (int c = 0; c < 640; ++c) obs->intensityImage.at<cv::Vec3b>(r, c) = cv::Vec3b(std::uint8_t(c / 3), std::uint8_t(r / 2), std::uint8_t(40 * i));
    obs->cameraParamsIntensity = obs->cameraParams;
    f.observations.push_back(obs);
    f.poses.emplace_back(1.3 + 0.01 * i, 0.6, 1.5, 0.05 * i, 0.3, 0.02 * i);
  }
  VoxelMapOptions o = options();
  o.colour = true;
  RemappableVoxelMap map = remappable(o, f);
  auto colours = [](const VoxelMap& m) {
    std::map<std::tuple<int, int, int>, int> out;
    m.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel&) {
      if (const auto c = m.colourOf(i)) out[{i.x(), i.y(), i.z()}] = c->r | c->g << 8 | c->b << 16;
    });
    return out;
  };
  std::vector<Pose3D> poses = f.poses;
  std::mt19937 random(17);
  poses[2] = corrected(poses[2], random);
  map.updatePoses({{2, poses[2]}});
  const VoxelMap fresh = freshBuild(o, f, poses);
  expectSameMap(map.map(), fresh, "coloured, after a pose update");
  EXPECT_TRUE(colours(map.map()) == colours(fresh)) << "fused colours differ";
  EXPECT_GT(colours(fresh).size(), 1000u);
  map.remove(4);
  EXPECT_TRUE(colours(map.map()) == colours(freshBuild(o, f, poses, {4}))) << "fused colours differ after a removal";
}

TEST(RemappableVoxelMap, RangeUncertaintyBandsComeOutAsAFreshBuildsDo) {
  // The σ model's band updates are recorded per voxel: moving and removing frames replays them.
  const RemapFrames f = tumFrames(6);
  VoxelMapOptions o = options();
  o.occupancy.sensor_model = SensorModel::range_uncertainty;
  RemappableVoxelMap map = remappable(o, f);
  std::vector<Pose3D> poses = f.poses;
  std::mt19937 random(23);
  poses[1] = corrected(poses[1], random);
  poses[5] = corrected(poses[5], random);
  map.updatePoses({{1, poses[1]}, {5, poses[5]}});
  expectSameMap(map.map(), freshBuild(o, f, poses), "σ model, after two pose updates");
  map.remove(3);
  expectSameMap(map.map(), freshBuild(o, f, poses, {3}), "σ model, after a removal");
}

TEST(RemappableVoxelMap, KeepsATumFrameInWellUnderAMegabyte) {
  const RemapFrames f = tumFrames(3);
  const RemappableVoxelMap map = remappable(options(), f);
  EXPECT_LT(map.keptBytes() / 3, 700'000u) << "a 640×480 float range image alone is 1.2 MB";
}

TEST(RemappableVoxelMap, RefusesWhatItCannotReplay) {
  VoxelMapOptions projective = options();
  projective.insertion = VoxelInsertion::projective;
  EXPECT_THROW(RemappableVoxelMap{projective}, std::invalid_argument);
  RemappableVoxelMap map(options());
  map.insert(5, test::tumDepthObservation(0), Pose3D());
  EXPECT_THROW(map.insert(5, test::tumDepthObservation(1), Pose3D()), std::invalid_argument);
  EXPECT_THROW(map.updatePoses({{7, Pose3D()}}), std::out_of_range);
}

TEST(RemappableVoxelMap, KittiScansRemapExactly) {
  const RemapFrames f = test::kittiRemapFrames();
  if (f.observations.empty()) GTEST_SKIP() << "shared KITTI scans not found";
  const VoxelMapOptions o = options(0.2);
  RemappableVoxelMap map = remappable(o, f);
  std::vector<Pose3D> poses = f.poses;
  std::mt19937 random(3);
  poses[1] = corrected(poses[1], random);
  map.updatePoses({{1, poses[1]}});
  expectSameMap(map.map(), freshBuild(o, f, poses), "KITTI after a pose update");
  map.remove(2);
  expectSameMap(map.map(), freshBuild(o, f, poses, {2}), "KITTI after a removal");
}

TEST(RemappableVoxelMap, SpilledScansRemapExactlyAndLeaveNoFiles) {
  const SpillFolder spill;
  const std::filesystem::path folder = spill.path / "kept";
  const RemapFrames f = tumFrames(6);
  std::size_t in_memory_bytes = 0;
  {
    RemappableVoxelMap in_memory = remappable(options(), f);
    in_memory_bytes = in_memory.keptBytes();
    RemappableVoxelMap map(options(), Eigen::Vector3d::Zero(), {}, folder);
    for (std::size_t i = 0; i < f.observations.size(); ++i) map.insert(ScanId(i), *f.observations[i], f.poses[i]);
    const auto files = [&] { return std::distance(std::filesystem::directory_iterator(folder), {}); };
    EXPECT_EQ(files(), 6);
    EXPECT_LT(map.keptBytes() * 2, in_memory_bytes) << "the compressed observations should be in the files";
    std::vector<Pose3D> poses = f.poses;
    std::mt19937 random(31);
    poses[2] = corrected(poses[2], random);
    map.updatePoses({{2, poses[2]}});
    expectSameMap(map.map(), freshBuild(options(), f, poses), "spilled, after a pose update");
    map.remove(4);
    EXPECT_EQ(files(), 5);
    expectSameMap(map.map(), freshBuild(options(), f, poses, {4}), "spilled, after a removal");
  }
  EXPECT_TRUE(std::filesystem::is_empty(folder)) << "the spill files outlived their map";
}

TEST(RemappableVoxelMap, ADamagedSpillFileIsAnErrorNamingItAndChangesNothing) {
  const SpillFolder spill;
  const RemapFrames f = tumFrames(2);
  RemappableVoxelMap map(options(), Eigen::Vector3d::Zero(), {}, spill.path);
  for (std::size_t i = 0; i < f.observations.size(); ++i) map.insert(ScanId(i), *f.observations[i], f.poses[i]);
  const std::string before = btBytes(map.map());
  const std::string file = (spill.path / "scan-1.kept").string();
  const auto expectFileError = [&](const std::string& what) {
    try {
      map.updatePoses({{0, f.poses[1]}, {1, f.poses[0]}});
      ADD_FAILURE() << what << ": no error";
    } catch (const FileError& e) {
      EXPECT_EQ(e.path(), file) << what;
    }
    EXPECT_EQ(btBytes(map.map()), before) << what << ": the map changed";
    EXPECT_EQ(map.robotPose(0).translation(), f.poses[0].translation()) << what;
  };
  std::string bytes = test::readFileBytes(file);
  std::filesystem::resize_file(file, bytes.size() / 2);
  expectFileError("a truncated spill file");
  bytes[bytes.size() / 2] = char(bytes[bytes.size() / 2] ^ 0x5a);  // inside the compressed range image
  std::ofstream(file, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
  expectFileError("a changed byte");
  std::filesystem::remove(file);
  expectFileError("a missing spill file");
}
