#include <ObservationFixtures.h>

#include <TestData.h>
#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/CompressedInputFile.h>
#include <rangemap/observation/ExternalStorageFiles.h>
#include <rangemap/files/FileError.h>
#include <rangemap/observation/LazyLoadPath.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <zlib.h>
#include <zstd.h>

#include <cstring>
#include <fstream>

using namespace rangemap;
using rangemap::test::TempDir;
using ::testing::HasSubstr;

namespace {


template <class T>
void put(std::vector<std::uint8_t>& out, T v) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
  out.insert(out.end(), p, p + sizeof(T));
}

Observation3DRangeScan projectedObservation() {
  const TCamera cam = rangemap::test::makeCamera(32, 24, 30, 30, 15.5, 11.5);
  auto obs = rangemap::test::makeObservation(cam, true, [](int r, int c) {
    return (r * 7 + c) % 11 ? 0.5f + 0.001f * static_cast<float>(r * 32 + c) : 0.0f;  // whole mm
  });
  obs.project3DPointsFromDepthImage();
  return obs;
}

}  // namespace

TEST(ExternalStorage, PointsBinaryRoundTripUsesMrptLayout) {
  TempDir dir;
  auto obs = projectedObservation();
  const auto x = obs.points3D_x, y = obs.points3D_y, z = obs.points3D_z;
  obs.points3D_convertToExternalStorage("obs0_points.bin", dir.str());
  EXPECT_TRUE(obs.points3D_isExternallyStored());
  EXPECT_TRUE(obs.hasPoints3D);
  EXPECT_TRUE(obs.points3D_x.empty());
  EXPECT_EQ(obs.points3D_getExternalStorageFile(), "obs0_points.bin");
  EXPECT_EQ(obs.points3D_getExternalStorageFileAbsolutePath(), dir.str("obs0_points.bin"));

  // The file is gzip holding three MRPT vectors: uint32 n then n float32, for x, y, z.
  EXPECT_EQ(detectCompression(dir.str("obs0_points.bin")), Compression::gzip);
  const auto raw = rangemap::test::readGzipFile(dir.str("obs0_points.bin"));
  ASSERT_EQ(raw.size(), 12 + 12 * x.size());
  std::uint32_t n;
  std::memcpy(&n, raw.data(), 4);
  EXPECT_EQ(n, x.size());
  float y0;
  std::memcpy(&y0, raw.data() + 4 + 4 * n + 4, 4);
  EXPECT_EQ(y0, y[0]);

  obs.load();
  EXPECT_EQ(obs.points3D_x, x);
  EXPECT_EQ(obs.points3D_y, y);
  EXPECT_EQ(obs.points3D_z, z);
  obs.unload();
  EXPECT_TRUE(obs.points3D_x.empty());
  EXPECT_EQ(obs.points3D_x.capacity(), 0u);
  obs.load();
  EXPECT_EQ(obs.points3D_z, z);
}

TEST(ExternalStorage, PointsTextRoundTripBothLayouts) {
  TempDir dir;
  const std::vector<float> x = {1.5f, -2.25f, 3.0001f, 0.1f}, y = {0, 1, 2, 3}, z = {-1, -2, -3, 1e-7f};
  writeExternalPointsFile(dir.str("p.txt"), x, y, z);
  std::vector<float> a, b, c;
  readExternalPointsFile(dir.str("p.txt"), a, b, c);
  EXPECT_EQ(a, x);
  EXPECT_EQ(b, y);
  EXPECT_EQ(c, z);
  // MRPT 3.x writes one point per row.
  std::ofstream(dir.str("p3.txt")) << "1 2 3\n4 5 6\n7 8 9\n10 11 12\n";
  readExternalPointsFile(dir.str("p3.txt"), a, b, c);
  EXPECT_EQ(a, (std::vector<float>{1, 4, 7, 10}));
  EXPECT_EQ(c, (std::vector<float>{3, 6, 9, 12}));
  std::ofstream(dir.str("bad.txt")) << "1 2 3\n4 x 6\n";
  try {
    readExternalPointsFile(dir.str("bad.txt"), a, b, c);
    FAIL() << "expected a FileError";
  } catch (const FileError& e) {
    EXPECT_EQ(e.line(), 2u);
    EXPECT_THAT(e.what(), HasSubstr("bad.txt:2"));
  }
}

TEST(ExternalStorage, RangeImageRoundTripInUint16Units) {
  TempDir dir;
  auto obs = projectedObservation();
  const RangeImage original = obs.rangeImage;
  obs.rangeImage_convertToExternalStorage("obs0_range.bin", dir.str());
  EXPECT_TRUE(obs.rangeImage_isExternallyStored());
  EXPECT_EQ(obs.rangeImage.size(), 0);
  const auto raw = rangemap::test::readGzipFile(dir.str("obs0_range.bin"));
  ASSERT_EQ(raw.size(), 8 + 2u * 32 * 24);
  std::uint32_t rows, cols;
  std::memcpy(&rows, raw.data(), 4);
  std::memcpy(&cols, raw.data() + 4, 4);
  EXPECT_EQ(rows, 24u);
  EXPECT_EQ(cols, 32u);
  std::uint16_t v;
  std::memcpy(&v, raw.data() + 8 + 2 * 1, 2);
  EXPECT_EQ(v, 501);  // pixel (0, 1) = 0.501 m = 501 mm
  obs.load();
  ASSERT_EQ(obs.rangeImage.rows(), 24);
  EXPECT_LE((obs.rangeImage - original).cwiseAbs().maxCoeff(), 0.0005f);
  // Projection of a loaded external range image gives the same cloud.
  auto fresh = projectedObservation();
  obs.project3DPointsFromDepthImage();
  EXPECT_EQ(obs.points3D_x.size(), fresh.points3D_x.size());
}

TEST(ExternalStorage, RangeTextRoundTripAndOverflowIsAnError) {
  TempDir dir;
  RangeImage img(2, 3);
  img << 1.0f, 0.0f, 2.5f, 0.001f, NAN, 65.535f;
  writeExternalRangeFile(dir.str("r.txt"), img, 0.001f);
  const RangeImage back = readExternalRangeFile(dir.str("r.txt"), RangeFileEncoding::units_uint16, 0.001f);
  EXPECT_FLOAT_EQ(back(0, 2), 2.5f);
  EXPECT_EQ(back(1, 1), 0.0f);  // NaN is stored as "no return"
  EXPECT_NEAR(back(1, 2), 65.535f, 1e-5);
  img(0, 0) = 70.0f;  // > 65535 mm
  EXPECT_THROW(writeExternalRangeFile(dir.str("r2.bin"), img, 0.001f), std::range_error);
  EXPECT_FALSE(std::filesystem::exists(dir.str("r2.bin")));
}

TEST(ExternalStorage, ReadsMrpt1FramedFloatMatrix) {
  TempDir dir;
  std::vector<std::uint8_t> b;
  const std::string name = "CMatrix";
  b.push_back(static_cast<std::uint8_t>(0x80 | name.size()));
  b.insert(b.end(), name.begin(), name.end());
  b.push_back(0);  // version
  put<std::uint32_t>(b, 2);
  put<std::uint32_t>(b, 2);
  for (float f : {1.25f, 0.0f, 3.5f, 4.125f}) put(b, f);
  b.push_back(0x88);
  rangemap::test::writeFileBytes(dir.str("legacy.bin"), b);
  const RangeImage img = readExternalRangeFile(dir.str("legacy.bin"), RangeFileEncoding::legacy_float_matrix, 0.001f);
  ASSERT_EQ(img.rows(), 2);
  EXPECT_EQ(img(0, 0), 1.25f);
  EXPECT_EQ(img(1, 1), 4.125f);
  b.back() = 0x00;  // corrupt end marker
  rangemap::test::writeFileBytes(dir.str("legacy_bad.bin"), b);
  EXPECT_THROW(readExternalRangeFile(dir.str("legacy_bad.bin"), RangeFileEncoding::legacy_float_matrix, 0.001f), FileError);
}

TEST(ExternalStorage, ReadsZstdCompressedFiles) {
  TempDir dir;
  std::vector<std::uint8_t> raw;
  for (int k = 0; k < 3; ++k) {
    put<std::uint32_t>(raw, 2);
    put(raw, 1.0f + float(k));
    put(raw, 2.0f + float(k));
  }
  std::vector<std::uint8_t> z(ZSTD_compressBound(raw.size()));
  z.resize(ZSTD_compress(z.data(), z.size(), raw.data(), raw.size(), 1));
  rangemap::test::writeFileBytes(dir.str("p.bin"), z);
  std::vector<float> x, y, zz;
  readExternalPointsFile(dir.str("p.bin"), x, y, zz);
  EXPECT_EQ(zz, (std::vector<float>{3.0f, 4.0f}));
}

TEST(ExternalStorage, MissingTruncatedAndOversizedFilesGiveClearErrors) {
  TempDir dir;
  Observation3DRangeScan obs;
  obs.setExternalStorageBaseDir(dir.str());
  obs.points3D_setExternalStorage("nowhere.bin");
  try {
    obs.load();
    FAIL();
  } catch (const FileError& e) {
    EXPECT_THAT(e.what(), HasSubstr(dir.str("nowhere.bin")));
  }
  // Truncated inside the y vector.
  std::vector<std::uint8_t> b;
  put<std::uint32_t>(b, 3);
  for (int i = 0; i < 3; ++i) put(b, 1.0f);
  put<std::uint32_t>(b, 3);
  put(b, 1.0f);
  rangemap::test::writeFileBytes(dir.str("trunc.bin"), gzipCompress(b));
  std::vector<float> x, y, z;
  try {
    readExternalPointsFile(dir.str("trunc.bin"), x, y, z);
    FAIL();
  } catch (const FileError& e) {
    EXPECT_EQ(e.offset(), 20u);
    EXPECT_THAT(e.what(), HasSubstr("truncated"));
  }
  // A count claiming 4 G points in a 12-byte file: an error, not a 16 GB allocation.
  std::vector<std::uint8_t> huge;
  put<std::uint32_t>(huge, 0xFFFFFFF0u);
  put(huge, 1.0f);
  put(huge, 2.0f);
  rangemap::test::writeFileBytes(dir.str("huge.bin"), huge);
  EXPECT_THROW(readExternalPointsFile(dir.str("huge.bin"), x, y, z), FileError);
  // An implausible range image size.
  std::vector<std::uint8_t> big;
  put<std::uint32_t>(big, 100000);
  put<std::uint32_t>(big, 100000);
  rangemap::test::writeFileBytes(dir.str("big.bin"), big);
  EXPECT_THROW(readExternalRangeFile(dir.str("big.bin"), RangeFileEncoding::units_uint16, 0.001f), FileError);
  // A corrupt gzip stream.
  auto gz = gzipCompress(std::vector<std::uint8_t>(1000, 7));
  gz[gz.size() / 2] ^= 0xFF;
  rangemap::test::writeFileBytes(dir.str("corrupt.bin"), gz);
  EXPECT_THROW(readExternalPointsFile(dir.str("corrupt.bin"), x, y, z), FileError);
}

TEST(ExternalStorage, PathsResolveAgainstObservationThenGlobalBase) {
  Observation3DRangeScan obs;
  obs.points3D_setExternalStorage("a/b.bin");
  const std::string saved = getLazyLoadPathBase();
  setLazyLoadPathBase("/data/run1_Images");
  EXPECT_EQ(obs.points3D_getExternalStorageFileAbsolutePath(), "/data/run1_Images/a/b.bin");
  obs.setExternalStorageBaseDir("/other/");
  std::string out;
  obs.points3D_getExternalStorageFileAbsolutePath(out);
  EXPECT_EQ(out, "/other/a/b.bin");
  obs.rangeImage_setExternalStorage("/abs/range.bin");
  EXPECT_EQ(obs.rangeImage_getExternalStorageFileAbsolutePath(), "/abs/range.bin");
  obs.rangeImage_setExternalStorage("C:\\data\\r.bin");
  EXPECT_EQ(obs.rangeImage_getExternalStorageFileAbsolutePath(), "C:\\data\\r.bin");
  EXPECT_TRUE(obs.rangeImage_isExternallyStored());
  obs.rangeImage_forceResetExternalStorage();
  EXPECT_FALSE(obs.rangeImage_isExternallyStored());
  setLazyLoadPathBase(saved);
}

TEST(ExternalStorage, FailedWriteLeavesExistingFileUntouched) {
  TempDir dir;
  const std::string path = dir.str("keep.bin");
  std::ofstream(path) << "old contents";
  RangeImage img(1, 1);
  img(0, 0) = 1e6f;  // does not fit in uint16 mm: the write fails before the rename
  EXPECT_THROW(writeExternalRangeFile(path, img, 0.001f), std::range_error);
  std::ifstream in(path);
  std::string s((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(s, "old contents");
  EXPECT_THROW(writeFileAtomically(dir.str("no/such/dir/f.bin"), std::vector<std::uint8_t>{1}), FileError);
  // No temporary files are left behind.
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
}

// A file written as it is made: pieces smaller and larger than the buffer arrive in order; the
// old file stands until commit(), and a writer dropped before it leaves neither a change nor a
// temporary behind.
TEST(ExternalStorage, AtomicFileWriterStreamsAndCommitsOrLeavesTheOldFile) {
  TempDir dir;
  const std::string path = dir.str("out.bin");
  std::ofstream(path) << "old contents";
  std::string expected;
  {
    AtomicFileWriter out(path, 64);
    for (int i = 0; i < 300; ++i) {
      const std::string piece(std::size_t(i % 97), char('a' + i % 26));
      out.write(piece);
      expected += piece;
    }
    EXPECT_EQ(out.size(), expected.size());
    EXPECT_EQ(rangemap::test::readFileBytes(path), "old contents") << "nothing moves before commit()";
  }
  EXPECT_EQ(rangemap::test::readFileBytes(path), "old contents") << "dropped without commit()";
  {
    AtomicFileWriter out(path, 64);
    out.write(expected);
    out.write("!", 1);
    out.commit();
  }
  EXPECT_EQ(rangemap::test::readFileBytes(path), expected + "!");
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1u) << "no temporary left";
  EXPECT_THROW(AtomicFileWriter(dir.str("no/such/dir/f.bin")), FileError);
}

// A look-ahead hands bytes back: they are read again, in order, with the offset moved back,
// for plain, gzip and zstd streams alike, also when the look-ahead reached the end.
TEST(CompressedInput, UnreadBytesAreReadAgain) {
  TempDir dir;
  std::vector<std::uint8_t> raw(1000);
  for (std::size_t i = 0; i < raw.size(); ++i) raw[i] = std::uint8_t(i * 7);
  std::vector<std::uint8_t> z(ZSTD_compressBound(raw.size()));
  z.resize(ZSTD_compress(z.data(), z.size(), raw.data(), raw.size(), 1));
  rangemap::test::writeFileBytes(dir.str("plain"), raw);
  rangemap::test::writeFileBytes(dir.str("gz"), gzipCompress(raw));
  rangemap::test::writeFileBytes(dir.str("zst"), z);
  for (const char* name : {"plain", "gz", "zst"}) {
    CompressedInputFile in(dir.str(name));
    std::vector<std::uint8_t> got(600);
    ASSERT_EQ(in.read(got.data(), 600), 600u);
    in.unread(got.data() + 100, 500);
    EXPECT_EQ(in.offset(), 100u);
    std::vector<std::uint8_t> rest(2000);
    rest.resize(in.read(rest.data(), rest.size()));
    EXPECT_EQ(rest, std::vector<std::uint8_t>(raw.begin() + 100, raw.end())) << name;
    EXPECT_TRUE(in.eof());
    in.unread(rest.data() + rest.size() - 3, 3);
    EXPECT_FALSE(in.eof());
    EXPECT_EQ(in.readValue<std::uint8_t>("last bytes"), raw[997]);
    EXPECT_EQ(in.offset(), 998u);
  }
}
