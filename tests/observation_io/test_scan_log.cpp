// OctoMap's plain-text scan logs (log2graph's input): the reader against OctoMap's own
// ScanGraph::readPlainASCII on logs written in every way OctoMap reads them, the Euler angles'
// quaternion against octomath's bit for bit, compressed logs, and every malformed line.
#include <TestData.h>
#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/FileError.h>
#include <rangemap/observation/io/ScanLogReader.h>

#include <gtest/gtest.h>
#include <octomap/ScanGraph.h>
#include <zstd.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <span>

using namespace rangemap;

namespace {

/// A log of `nodes` turned scans, each number written one of several ways OctoMap's reader
/// takes (round-trip digits, a few digits, a leading '+', exponents, tabs, an extra column),
/// with the lines OctoMap skips (comments, indented lines, empty lines) between them.
std::string makeLog(int nodes, int points, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coord(-12.0f, 12.0f);
  std::uniform_real_distribution<float> angle(-3.1f, 3.1f);
  std::uniform_int_distribution<int> style(0, 4);
  auto number = [&](float v) {
    char b[64];
    switch (style(rng)) {
      case 0:
        std::snprintf(b, sizeof b, "%.9g", double(v));
        break;
      case 1:
        std::snprintf(b, sizeof b, "%.3f", double(v));
        break;
      case 2:
        std::snprintf(b, sizeof b, "%+.6f", double(v));
        break;
      case 3:
        std::snprintf(b, sizeof b, "%.8e", double(v));
        break;
      default:
        std::snprintf(b, sizeof b, "%.2f", double(v));
        break;
    }
    return std::string(b);
  };
  std::string log = "# a scan log, as log2graph reads it\n\n";
  for (int n = 0; n < nodes; ++n) {
    log += "NODE " + number(coord(rng)) + " " + number(coord(rng)) + " " + number(coord(rng) / 8) + " " +
           number(angle(rng)) + " " + number(angle(rng) / 3) + " " + number(angle(rng)) + "\n";
    for (int i = 0; i < points; ++i) {
      const char* sep = i % 7 == 0 ? "\t" : " ";
      log += number(coord(rng)) + sep + number(coord(rng)) + sep + number(coord(rng) / 4);
      if (i % 5 == 0) log += " 0.73";  // an intensity column: read past, as OctoMap does
      log += i % 11 == 0 ? "\r\n" : "\n";
      if (i % 13 == 0) log += "# a comment\n";
      if (i % 17 == 0) log += " 99 99 99 an indented line, skipped\n";
    }
  }
  return log;
}

/// Every node our reader gives, checked against OctoMap's reading of the same file.
std::size_t expectOctomapsReading(const std::string& path, const std::string& reference_path) {
  octomap::ScanGraph reference;
  reference.readPlainASCII(reference_path);
  io::ScanLogReader reader(path);
  std::size_t n = 0;
  for (auto it = reference.begin(); it != reference.end(); ++it, ++n) {
    std::optional<io::ScanGraphNode> node = reader.next();
    if (!node) {
      ADD_FAILURE() << "fewer nodes than OctoMap reads";
      break;
    }
    const octomap::ScanNode& ref = **it;
    EXPECT_EQ(node->id, n);
    EXPECT_EQ(node->points.size(), ref.scan->size());
    for (std::size_t i = 0; i < std::min<std::size_t>(node->points.size(), ref.scan->size()); ++i) {
      const octomap::point3d& p = (*ref.scan)[i];
      EXPECT_EQ(node->points[i], Eigen::Vector3f(p.x(), p.y(), p.z())) << "node " << n << ", point " << i;
    }
    EXPECT_EQ(node->translation, Eigen::Vector3f(ref.pose.x(), ref.pose.y(), ref.pose.z())) << "node " << n;
    EXPECT_EQ(node->rotation,
              Eigen::Vector4f(ref.pose.rot().u(), ref.pose.rot().x(), ref.pose.rot().y(), ref.pose.rot().z()))
        << "node " << n;
  }
  EXPECT_FALSE(reader.next());
  EXPECT_EQ(reader.nodesRead(), n);
  return n;
}

void expectFileError(const std::string& path, const std::string& needle, std::uint64_t line) {
  try {
    io::ScanLogReader reader(path);
    while (reader.next()) {
    }
    ADD_FAILURE() << "no error for " << path << " (" << needle << ")";
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(ScanLog, ReadsWhatOctomapReads) {
  test::TempDir dir;
  test::writeFileBytes(dir.str("s.log"), makeLog(5, 700, 3));
  EXPECT_EQ(expectOctomapsReading(dir.str("s.log"), dir.str("s.log")), 5u);
  EXPECT_TRUE(io::ScanLogReader::looksLike(dir.str("s.log")));
}

TEST(ScanLog, CompressedLogsAreTheSameLog) {
  test::TempDir dir;
  const std::string log = makeLog(3, 400, 9);
  test::writeFileBytes(dir.str("s.log"), log);
  const std::span bytes(reinterpret_cast<const std::uint8_t*>(log.data()), log.size());
  test::writeFileBytes(dir.str("s.log.gz"), gzipCompress(bytes));
  std::vector<std::uint8_t> z(ZSTD_compressBound(log.size()));
  z.resize(ZSTD_compress(z.data(), z.size(), log.data(), log.size(), 1));
  test::writeFileBytes(dir.str("s.log.zst"), z);
  for (const char* name : {"s.log.gz", "s.log.zst"}) {
    EXPECT_EQ(expectOctomapsReading(dir.str(name), dir.str("s.log")), 3u) << name;
    EXPECT_TRUE(io::ScanLogReader::looksLike(dir.str(name))) << name;
  }
}

// Pose6D(x, y, z, roll, pitch, yaw)'s rotation is octomath::Quaternion(roll, pitch, yaw): ours
// must be the same floats, including at the angles where the matrix's diagonal terms vanish.
TEST(ScanLog, EulerQuaternionIsOctomathsBitForBit) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> angle(-3.2f, 3.2f);
  const float pi = 3.14159265f;
  std::vector<std::array<float, 3>> angles = {{0, 0, 0},           {pi, 0, 0},       {0, pi, 0},    {0, 0, pi},
                                              {pi / 2, pi / 2, 0}, {0, -pi / 2, pi}, {-pi, pi, -pi}};
  for (int i = 0; i < 20000; ++i) angles.push_back({angle(rng), angle(rng), angle(rng)});
  for (const auto& [r, p, y] : angles) {
    const octomath::Quaternion q(static_cast<double>(r), static_cast<double>(p), static_cast<double>(y));
    ASSERT_EQ(io::octomathQuaternionFromEuler(r, p, y), Eigen::Vector4f(q.u(), q.x(), q.y(), q.z()))
        << r << " " << p << " " << y;
  }
}

TEST(ScanLog, LinesOctomapWouldMisreadAreReadAsMeant) {
  test::TempDir dir;
  // Whitespace-only lines are skipped (OctoMap would add a point of zeros and uninitialised
  // values), and a last line without a line end is read (OctoMap drops it).
  test::writeFileBytes(dir.str("a.log"), "NODE 1 2 3 0 0 0\n\t\n\r\n4 5 6\n7 8 9");
  io::ScanLogReader reader(dir.str("a.log"));
  const auto node = reader.next();
  ASSERT_TRUE(node);
  EXPECT_EQ(node->points, (std::vector<Eigen::Vector3f>{{4, 5, 6}, {7, 8, 9}}));
  EXPECT_EQ(node->translation, Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(node->rotation, Eigen::Vector4f(1, 0, 0, 0));
  EXPECT_FALSE(reader.next());
  // A node without points is a node, and a log of comments is a log of none.
  test::writeFileBytes(dir.str("b.log"), "NODE 0 0 0 0 0 0\nNODE 1 0 0 0 0 0\n1 1 1\n");
  io::ScanLogReader two(dir.str("b.log"));
  EXPECT_TRUE(two.next()->points.empty());
  EXPECT_EQ(two.next()->points.size(), 1u);
  EXPECT_FALSE(two.next());
  test::writeFileBytes(dir.str("c.log"), "# nothing\n");
  EXPECT_FALSE(io::ScanLogReader(dir.str("c.log")).next());
  EXPECT_FALSE(io::ScanLogReader::looksLike(dir.str("c.log")));
  // NaN points pass (the maps drop and count them); a pose that is not finite is an error.
  test::writeFileBytes(dir.str("d.log"), "NODE 0 0 0 0 0 0\nnan 1 1\n");
  EXPECT_TRUE(std::isnan(io::ScanLogReader(dir.str("d.log")).next()->points[0].x()));
}

TEST(ScanLog, MalformedLinesAreFileErrorsNamingTheLine) {
  test::TempDir dir;
  auto log = [&](const std::string& name, const std::string& text) {
    test::writeFileBytes(dir.str(name), text);
    return dir.str(name);
  };
  test::writeFileBytes(dir.str("a.log"), "# c\n1 2 3\n");
  expectFileError(dir.str("a.log"), "a point before the first NODE", 2);
  expectFileError(log("b.log", "NODE 1 2 3 0 0\n"), "6 numbers expected, 5 found", 1);
  expectFileError(log("c.log", "NODE 1 2 3 0 0 0\n1 2\n"), "3 numbers expected, 2 found", 2);
  expectFileError(log("d.log", "NODE 1 2 3 0 0 0\n1 2 x\n"), "not a number: 'x'", 2);
  expectFileError(log("e.log", "NODE 1 2 3 0 0 0\n1 2,5 3\n"), "not a number: '2,5'", 2);
  expectFileError(log("f.log", "NODE 1 2 3 0 0 0\n\n1 2 1e50\n"), "'1e50' is beyond a float's range", 3);
  expectFileError(log("g.log", "NODE 1 2 inf 0 0 0\n"), "not finite", 1);
  expectFileError(log("h.log", "NODE 1 2 3 0 0 nan\n"), "not finite", 1);
  expectFileError(log("i.log", "NODE 1 2 3 0 0 0\n" + std::string(std::size_t(3) << 20, '1')), "longer than 1 MiB", 2);
  expectFileError(log("j.log", "NODE 1 2 3 0 0 0\n1 2 ++3\n"), "not a number: '++3'", 2);
  // A missing file is a FileError too; a binary file is not a log.
  EXPECT_THROW(io::ScanLogReader(dir.str("missing.log")), FileError);
  EXPECT_FALSE(io::ScanLogReader::looksLike(dir.str("missing.log")));
  EXPECT_FALSE(io::ScanLogReader::looksLike(test::projectData("octomap/spherical_scan.graph").string()));
}
