// project-depth: projects one depth image to a 3D point cloud with rangemap and reports what it
// produced. Until map-build exists, this is the project's runnable sample.
#include <rangemap/core/KernelLevel.h>
#include <rangemap/observation/DepthProjection.h>
#include <rangemap/observation/Observation3DRangeScan.h>

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <vector>

namespace {

struct Options {
  std::string depth_png;
  std::vector<double> intrinsics = {525.0, 525.0, 319.5, 239.5};  // TUM's default depth camera
  double depth_factor = 5000.0;                                     // TUM: 5000 units per metre
  bool range_mode = false;
};

rangemap::Observation3DRangeScan loadDepthImage(const Options& opt) {
  const cv::Mat raw = cv::imread(opt.depth_png, cv::IMREAD_ANYDEPTH);
  if (raw.empty()) throw std::runtime_error(opt.depth_png + ": cannot read as an image");
  if (raw.type() != CV_16UC1 && raw.type() != CV_32FC1) {
    throw std::runtime_error(opt.depth_png + ": expected a 16-bit or float single-channel depth image");
  }
  rangemap::Observation3DRangeScan obs;
  obs.cameraParams.ncols = static_cast<std::uint32_t>(raw.cols);
  obs.cameraParams.nrows = static_cast<std::uint32_t>(raw.rows);
  obs.cameraParams.fx = opt.intrinsics[0];
  obs.cameraParams.fy = opt.intrinsics[1];
  obs.cameraParams.cx = opt.intrinsics[2];
  obs.cameraParams.cy = opt.intrinsics[3];
  obs.range_is_depth = !opt.range_mode;
  obs.hasRangeImage = true;
  obs.rangeImage_setSize(raw.rows, raw.cols);
  cv::Mat metres;
  raw.convertTo(metres, CV_32FC1, 1.0 / opt.depth_factor);
  for (int r = 0; r < raw.rows; ++r) {
    std::copy_n(metres.ptr<float>(r), raw.cols, obs.rangeImage.row(r).data());
  }
  return obs;
}

void report(const Options& opt, const rangemap::Observation3DRangeScan& obs, double ms) {
  const std::size_t n = obs.points3D_x.size();
  const auto pixels = static_cast<std::size_t>(obs.rangeImage.size());
  std::printf("input:      %s (%ldx%ld)\n", opt.depth_png.c_str(), static_cast<long>(obs.rangeImage.cols()),
              static_cast<long>(obs.rangeImage.rows()));
  std::printf("camera:     fx=%.2f fy=%.2f cx=%.2f cy=%.2f, %s, depth factor %.0f per metre\n",
              obs.cameraParams.fx, obs.cameraParams.fy, obs.cameraParams.cx, obs.cameraParams.cy,
              obs.range_is_depth ? "depth along the optical axis" : "Euclidean range", opt.depth_factor);
  std::printf("points:     %zu of %zu pixels valid (%.1f %%); the rest had no return\n", n, pixels,
              100.0 * static_cast<double>(n) / static_cast<double>(std::max<std::size_t>(pixels, 1)));
  if (n == 0) return;
  const auto [xmin, xmax] = std::minmax_element(obs.points3D_x.begin(), obs.points3D_x.end());
  const auto [ymin, ymax] = std::minmax_element(obs.points3D_y.begin(), obs.points3D_y.end());
  const auto [zmin, zmax] = std::minmax_element(obs.points3D_z.begin(), obs.points3D_z.end());
  std::vector<float> depth = obs.points3D_x;
  std::nth_element(depth.begin(), depth.begin() + static_cast<long>(n / 2), depth.end());
  std::printf("frame:      sensor frame, +X forward, +Y left, +Z up (metres)\n");
  std::printf("extent:     x [%.3f, %.3f]  y [%.3f, %.3f]  z [%.3f, %.3f]\n", *xmin, *xmax, *ymin,
              *ymax, *zmin, *zmax);
  std::printf("median x:   %.3f m\n", static_cast<double>(depth[n / 2]));
  const char* kernel = rangemap::kernelsMayUse(rangemap::KernelLevel::avx512) ? "AVX-512" : "scalar";
  std::printf("projection: %.3f ms (look-up table, %s kernel, after one warm-up run)\n", ms, kernel);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Projects a depth image to a 3D point cloud with rangemap and reports the result."};
  Options opt;
  app.add_option("depth_png", opt.depth_png, "16-bit depth image (e.g. a TUM RGB-D depth/*.png)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--intrinsics", opt.intrinsics, "fx fy cx cy of the depth camera")->expected(4);
  app.add_option("--depth-factor", opt.depth_factor, "image units per metre")->check(CLI::PositiveNumber);
  app.add_flag("--range-mode", opt.range_mode, "values are Euclidean ranges, not depths");
  app.footer("Example:\n  project-depth data/tum_rgbd_fr1_rpy_10/depth/1305031229.528784.png");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    auto obs = loadDepthImage(opt);
    obs.project3DPointsFromDepthImage(true);  // warm-up: builds the look-up table
    const auto t0 = std::chrono::steady_clock::now();
    obs.project3DPointsFromDepthImage(true);
    const auto t1 = std::chrono::steady_clock::now();
    report(opt, obs, std::chrono::duration<double, std::milli>(t1 - t0).count());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "project-depth: error: %s\n", e.what());
    return 1;
  }
}
