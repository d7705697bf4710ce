// OctoMap scan graphs (.graph): the reader against OctoMap's own ScanGraph::readBinary (on
// OctoMap's sample file and on graphs OctoMap's writeBinary makes), the world frame against
// graph2tree's own octomath steps bit for bit, and every way a file can be damaged.
#include <TestData.h>
#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/FileError.h>
#include <rangemap/observation/io/ScanGraphReader.h>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <octomap/ScanGraph.h>

#include <cstring>
#include <iterator>
#include <limits>
#include <random>

using namespace rangemap;

namespace {

/// A graph of `nodes` scans with turned poses and edges between neighbours, as OctoMap makes one;
/// every second node's quaternion `stretch` times unit length (OctoMap normalizes it in inverses
/// only).
void writeOctomapGraph(const std::string& path, int nodes, int points, unsigned seed, float stretch = 1.0f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coord(-12.0f, 12.0f);
  std::uniform_real_distribution<double> angle(-3.1, 3.1);
  octomap::ScanGraph graph;
  for (int n = 0; n < nodes; ++n) {
    auto* cloud = new octomap::Pointcloud();
    for (int i = 0; i < points; ++i) cloud->push_back(coord(rng), coord(rng), coord(rng) / 4);
    octomap::pose6d pose(coord(rng), coord(rng), coord(rng) / 8, angle(rng), angle(rng) / 3, angle(rng));
    if (n % 2 == 1) {
      const octomath::Quaternion q = pose.rot();
      pose.rot() = octomath::Quaternion(q.u() * stretch, q.x() * stretch, q.y() * stretch, q.z() * stretch);
    }
    graph.addNode(cloud, pose);
    graph.connectPrevious();
  }
  ASSERT_TRUE(graph.writeBinary(path));
}

/// Every node as our reader gives it, checked against OctoMap's reading of the same file.
std::vector<io::ScanGraphNode> expectOctomapsReading(const std::string& path) {
  octomap::ScanGraph reference;
  EXPECT_TRUE(reference.readBinary(path));
  io::ScanGraphReader reader(path);
  EXPECT_EQ(reader.size(), reference.size());
  std::vector<io::ScanGraphNode> nodes;
  for (auto it = reference.begin(); it != reference.end(); ++it) {
    std::optional<io::ScanGraphNode> node = reader.next();
    if (!node) {
      ADD_FAILURE() << "fewer nodes than OctoMap reads";
      break;
    }
    const octomap::ScanNode& ref = **it;
    EXPECT_EQ(node->id, ref.id);
    EXPECT_EQ(node->points.size(), ref.scan->size());
    for (std::size_t i = 0; i < std::min<std::size_t>(node->points.size(), ref.scan->size()); ++i) {
      const octomap::point3d& p = (*ref.scan)[i];
      EXPECT_EQ(node->points[i], Eigen::Vector3f(p.x(), p.y(), p.z())) << "node " << ref.id << ", point " << i;
    }
    EXPECT_EQ(node->translation, Eigen::Vector3f(ref.pose.x(), ref.pose.y(), ref.pose.z()));
    EXPECT_EQ(node->rotation, Eigen::Vector4f(ref.pose.rot().u(), ref.pose.rot().x(), ref.pose.rot().y(), ref.pose.rot().z()));
    nodes.push_back(std::move(*node));
  }
  EXPECT_FALSE(reader.next());
  EXPECT_EQ(reader.edges(), std::size_t(std::distance(reference.edges_begin(), reference.edges_end())));
  return nodes;
}

std::string sampleGraph() { return test::projectData("octomap/spherical_scan.graph").string(); }

void expectFileError(const std::string& path, const std::string& needle) {
  try {
    io::ScanGraphReader reader(path);
    while (reader.next()) {
    }
    ADD_FAILURE() << "no error for " << path;
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(ScanGraph, ReadsOctomapsSampleAsOctomapDoes) {
  const auto nodes = expectOctomapsReading(sampleGraph());
  ASSERT_EQ(nodes.size(), 1u);
  EXPECT_EQ(nodes[0].points.size(), 10201u);
}

TEST(ScanGraph, ReadsWhatOctomapWritesPlainAndCompressed) {
  test::TempDir dir;
  writeOctomapGraph(dir.str("g.graph"), 4, 500, 7);
  const auto nodes = expectOctomapsReading(dir.str("g.graph"));
  ASSERT_EQ(nodes.size(), 4u);
  const std::string bytes = test::readFileBytes(dir.str("g.graph"));
  const auto gz = gzipCompress(std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
  test::writeFileBytes(dir.str("g.graph.gz"), gz);
  io::ScanGraphReader reader(dir.str("g.graph.gz"));
  for (const auto& expected : nodes) {
    const auto node = reader.next();
    ASSERT_TRUE(node);
    EXPECT_EQ(node->points, expected.points);
  }
  EXPECT_FALSE(reader.next());
  EXPECT_EQ(reader.edges(), 3u);
}

// graph2tree's own steps, in octomath: frame_origin.inv().transform(t), scan.transform(pose),
// pose.transform(origin). Ours must give the same floats, point for point.
TEST(ScanGraph, WorldFrameIsGraph2treesBitForBit) {
  test::TempDir dir;
  writeOctomapGraph(dir.str("g.graph"), 6, 2000, 11, 1.0004f);
  octomap::ScanGraph reference;
  ASSERT_TRUE(reference.readBinary(dir.str("g.graph")));
  io::ScanGraphReader reader(dir.str("g.graph"));
  std::size_t moved_by_rounding = 0;
  for (auto it = reference.begin(); it != reference.end(); ++it) {
    io::ScanGraphNode node = *reader.next();
    io::ScanGraphNode global = node;
    const octomap::pose6d frame = (*it)->pose;
    const octomap::point3d sensor = frame.inv().transform(frame.trans());
    (*it)->scan->transform(frame);
    const octomap::point3d origin = frame.transform(sensor);
    const std::vector<Eigen::Vector3f> before = node.points;
    EXPECT_EQ(io::toWorldFrameAsGraph2tree(node), Eigen::Vector3f(origin.x(), origin.y(), origin.z()));
    for (std::size_t i = 0; i < node.points.size(); ++i) {
      const octomap::point3d& p = (*(*it)->scan)[i];
      ASSERT_EQ(node.points[i], Eigen::Vector3f(p.x(), p.y(), p.z())) << "point " << i;
      // The same rotation in double, rounded once, is another float now and then: the reason
      // the points are made with octomath's arithmetic and not Pose3D's.
      const Eigen::Quaterniond q(global.rotation[0], global.rotation[1], global.rotation[2], global.rotation[3]);
      const Eigen::Vector3f d = (q * before[i].cast<double>() + global.translation.cast<double>()).cast<float>();
      moved_by_rounding += d != node.points[i];
    }
    EXPECT_EQ(io::toWorldFrameAsGraph2tree(global, true), global.translation) << "-g: the node's own translation";
    EXPECT_EQ(global.points, before) << "-g: the points as they are";
  }
  EXPECT_GT(moved_by_rounding, 0u);
}

TEST(ScanGraph, EveryTruncationIsAFileErrorNamingTheFile) {
  test::TempDir dir;
  writeOctomapGraph(dir.str("g.graph"), 2, 3, 5);
  const std::string bytes = test::readFileBytes(dir.str("g.graph"));
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    test::writeFileBytes(dir.str("cut.graph"), bytes.substr(0, n));
    expectFileError(dir.str("cut.graph"), "truncated");
  }
  test::writeFileBytes(dir.str("long.graph"), bytes + "x");
  expectFileError(dir.str("long.graph"), "data after the last edge");
}

TEST(ScanGraph, DamagedFieldsAreNamed) {
  test::TempDir dir;
  writeOctomapGraph(dir.str("g.graph"), 2, 3, 5);
  const std::string good = test::readFileBytes(dir.str("g.graph"));
  auto damaged = [&](std::size_t at, const void* value, std::size_t size, const char* name) {
    std::string b = good;
    std::memcpy(b.data() + at, value, size);
    test::writeFileBytes(dir.str(name), b);
    return dir.str(name);
  };
  // A point count that would allocate 100 GB: an error at the end of the data, no allocation.
  const std::uint32_t huge = 0xFFFFFFFFu;
  expectFileError(damaged(4, &huge, 4, "count.graph"), "truncated");
  const std::uint32_t huge_nodes = 0xFFFFFFFFu;
  expectFileError(damaged(0, &huge_nodes, 4, "nodes.graph"), "node 2");  // the edges read as a third node
  const std::int32_t five = 5;
  expectFileError(damaged(8, &five, 4, "size.graph"), "size field 5, not 3");
  // Node 0's quaternion u at 8 + 3·28 + 28 + 4: twice as long a quaternion.
  const double two = 2.0;
  expectFileError(damaged(8 + 3 * 28 + 28 + 4, &two, 8, "quat.graph"), "length");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expectFileError(damaged(8 + 3 * 28 + 4, &nan, 8, "nan.graph"), "not finite");
  // The first edge's first node id (after both nodes and the edge count).
  const std::size_t node_bytes = 4 + 3 * 28 + 64 + 4;
  const std::uint32_t stranger = 99;
  expectFileError(damaged(4 + 2 * node_bytes + 4, &stranger, 4, "edge.graph"), "node id 99");
  expectFileError(dir.str("missing.graph"), "");
}
