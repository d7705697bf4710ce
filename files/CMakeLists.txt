# Files: atomic writes, errors that name the file and the place, compressed input, and the PNG
# and JPEG codecs (libpng, libjpeg-turbo, libdeflate; see ImageFiles.h for why not OpenCV's).
rangemap_add_library(files SOURCES
  src/AtomicFile.cpp
  src/CompressedInputFile.cpp
  src/ColourConversion.cpp
  src/FileError.cpp
  src/ImageFiles.cpp
  src/PngFastPath.cpp)
target_link_libraries(rangemap_files
  PUBLIC opencv_core
  PRIVATE rangemap::core PNG::PNG rangemap::deflate rangemap::turbojpeg ZLIB::ZLIB rangemap::zstd)
