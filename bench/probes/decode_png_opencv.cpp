// A fresh process that decodes one PNG with OpenCV's imgcodecs: the baseline of bench_image_files.
#include <opencv2/imgcodecs.hpp>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const cv::Mat img = cv::imread(argv[1], cv::IMREAD_UNCHANGED);
  std::printf("%dx%d\n", img.cols, img.rows);
  return img.empty() ? 1 : 0;
}
