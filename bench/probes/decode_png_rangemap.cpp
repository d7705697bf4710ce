// A fresh process that decodes one PNG with rangemap's readImageFile (libpng).
#include <rangemap/files/ImageFiles.h>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const cv::Mat img = rangemap::readImageFile(argv[1], rangemap::ImageMode::unchanged);
  std::printf("%dx%d\n", img.cols, img.rows);
  return img.empty() ? 1 : 0;
}
