// map-build's 3D view opened in a real browser (Debian's headless Chromium with its software
// WebGL): the first frame is drawn, the page counts the map's occupied voxels, the screenshot is
// not blank, and the console has no errors.
#include "MapBuildRunner.h"

#include <rangemap/files/ImageFiles.h>

#include <opencv2/core.hpp>

#include <set>

namespace rangemap::test {
namespace {

const char* chromium() {
  for (const char* c : {"/usr/bin/chromium", "/usr/bin/chromium-browser"}) {
    if (std::filesystem::exists(c)) return c;
  }
  return nullptr;
}

/// Runs headless Chromium on the page with these extra arguments; returns stdout and stderr.
std::string runChromium(const std::string& page, const std::string& args, const std::string& hash = "") {
  const std::string cmd = std::string("timeout 120 '") + chromium() +
                          "' --headless --no-sandbox --no-first-run --use-gl=swiftshader --enable-unsafe-swiftshader "
                          "--window-size=1200,800 --virtual-time-budget=4000 " + args + " 'file://" + page + hash + "' 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  ::pclose(p);
  return out;
}

/// The value of attribute `name` of the dumped page's <body>, or "".
std::string bodyAttribute(const std::string& dom, const std::string& name) {
  const std::size_t body = dom.find("<body"), end = dom.find('>', body);
  if (body == std::string::npos || end == std::string::npos) return "";
  const std::string tag = dom.substr(body, end - body), key = " " + name + "=\"";
  const std::size_t at = tag.find(key);
  if (at == std::string::npos) return "";
  const std::size_t from = at + key.size();
  return tag.substr(from, tag.find('"', from) - from);
}

TEST(HtmlViewInBrowser, TumMapRendersWithItsVoxelCount) {
  if (!chromium()) GTEST_SKIP() << "Chromium not installed (Debian: apt-get install chromium)";
  const TempDir dir;
  const std::string page = (dir.path() / "map.html").string(), cloud = (dir.path() / "map.pcd").string();
  const Result run = mapBuild({shippedTum(), "-o", page, "-o", cloud, "--quiet"});
  ASSERT_EQ(run.code, 0) << run.err;
  const std::size_t occupied = loadPcd(cloud).size();  // the occupied voxel centres of the same map
  ASSERT_GT(occupied, 1000u);

  const std::string dom = runChromium(page, "--enable-logging=stderr --v=0 --dump-dom");
  EXPECT_EQ(bodyAttribute(dom, "data-rendered"), "1") << dom.substr(0, 2000);
  EXPECT_EQ(bodyAttribute(dom, "data-errors"), "0");
  EXPECT_EQ(bodyAttribute(dom, "data-voxels"), std::to_string(occupied));
  EXPECT_EQ(bodyAttribute(dom, "data-level"), "0");
  for (const char* console_error : {"Uncaught", ":ERROR:CONSOLE", "] \"Error"}) {
    EXPECT_EQ(dom.find(console_error), std::string::npos) << "the console reports " << console_error;
  }

  // The free-space slice at 1 m (from the address, as a user can share a view): free cells shown.
  const std::string sliced = runChromium(page, "--dump-dom", "#free=1.0&colour=voxel");
  EXPECT_EQ(bodyAttribute(sliced, "data-errors"), "0");
  EXPECT_GT(std::atoi(bodyAttribute(sliced, "data-slice-cells").c_str()), 10) << sliced.substr(0, 2000);

  const std::string shot = (dir.path() / "shot.png").string();
  runChromium(page, "--screenshot=" + shot);
  const std::string png = readAll(shot);
  ASSERT_FALSE(png.empty()) << "no screenshot";
  const cv::Mat image = decodeImage(std::span(reinterpret_cast<const std::uint8_t*>(png.data()), png.size()), ImageMode::colour);
  ASSERT_EQ(image.cols, 1200);
  std::size_t not_background = 0;
  std::set<std::uint32_t> colours;
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      const cv::Vec3b p = image.at<cv::Vec3b>(r, c);
      colours.insert(std::uint32_t(p[0]) << 16 | std::uint32_t(p[1]) << 8 | p[2]);
      not_background += p != cv::Vec3b(0xf4, 0xf4, 0xf4);
    }
  }
  EXPECT_GT(not_background, std::size_t(image.total() / 20)) << "the screenshot is (nearly) blank";
  EXPECT_GT(colours.size(), 100u) << "the height colours are missing";
}

}  // namespace
}  // namespace rangemap::test
