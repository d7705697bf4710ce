#include <rangemap/observation/io/RawlogWriter.h>

#include <rangemap/files/ColourConversion.h>
#include <rangemap/files/FileError.h>

#include <zlib.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <vector>

namespace rangemap::io {

struct RawlogWriter::Impl {
  std::string path, tmp;
  gzFile gz = nullptr;
  std::vector<std::uint8_t> buf;  // one object at a time, then compressed

  template <class T>
  void put(T v) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    buf.insert(buf.end(), p, p + sizeof(T));
  }
  void putBool(bool b) { buf.push_back(b ? 1 : 0); }
  void putBytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(p);
    buf.insert(buf.end(), b, b + n);
  }
  void putString(const std::string& s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
    putBytes(s.data(), s.size());
  }
  void begin(const std::string& cls, std::uint8_t version) {
    buf.push_back(static_cast<std::uint8_t>(0x80 | cls.size()));
    putBytes(cls.data(), cls.size());
    buf.push_back(version);
  }
  void end() { buf.push_back(0x88); }
  void flush() {
    if (buf.empty()) return;
    if (gzwrite(gz, buf.data(), static_cast<unsigned>(buf.size())) != static_cast<int>(buf.size())) {
      throw FileError(path, "write failed (disk full?)");
    }
    buf.clear();
  }

  /// A range image as uint16 × rangeUnits (0: no return), row-major.
  void putRangeUnits(const RangeImage& R, float range_units) {
    for (Eigen::Index i = 0; i < R.size(); ++i) {
      const float m = R.data()[i];
      const double u = (std::isfinite(m) && m > 0) ? std::round(double(m) / double(range_units)) : 0.0;
      if (u > 65535) throw FileError(path, "range " + std::to_string(m) + " m does not fit in uint16 units of rangeUnits");
      put<std::uint16_t>(static_cast<std::uint16_t>(u));
    }
  }

  /// The pixel-label block v1: bit fields column-major at their width, then the label names
  /// as MRPT's std::map<uint32_t, std::string>.
  void putPixelLabels(const PixelLabels& labels) {
    put<std::uint8_t>(1);
    put<std::uint8_t>(labels.bitfield_bytes);
    put<std::uint32_t>(static_cast<std::uint32_t>(labels.rows())), put<std::uint32_t>(static_cast<std::uint32_t>(labels.cols()));
    for (Eigen::Index c = 0; c < labels.cols(); ++c) {
      for (Eigen::Index r = 0; r < labels.rows(); ++r) {
        const std::uint64_t v = labels.bits(r, c);
        for (unsigned k = 0; k < labels.bitfield_bytes; ++k) buf.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
      }
    }
    putString("std::map"), putString("uint32_t"), putString("std::string");
    put<std::uint32_t>(static_cast<std::uint32_t>(labels.names.size()));
    for (const auto& [id, name] : labels.names) put<std::uint32_t>(id), putString(name);
  }

  /// The extra range layers (v10), each as every MRPT writer stores it: name, (cols, rows), then
  /// the row-major uint16 values.
  void putLayers(const Observation3DRangeScan& obs) {
    if (obs.rangeImageOtherLayers.size() > 255) throw FileError(path, "a rawlog holds at most 255 extra range layers");
    put<std::uint8_t>(static_cast<std::uint8_t>(obs.rangeImageOtherLayers.size()));
    for (const auto& [name, layer] : obs.rangeImageOtherLayers) {
      // Readers take the main image's size for a layer: a layer of another size would come back wrong.
      const RangeImage& main = obs.rangeImage;
      if (main.size() > 0 && (layer.rows() != main.rows() || layer.cols() != main.cols())) {
        throw FileError(path, "range layer '" + name + "' is " + std::to_string(layer.rows()) + "x" + std::to_string(layer.cols()) +
                                  ", not the range image's " + std::to_string(main.rows()) + "x" + std::to_string(main.cols()));
      }
      putString(name);
      put<std::uint32_t>(static_cast<std::uint32_t>(layer.cols())), put<std::uint32_t>(static_cast<std::uint32_t>(layer.rows()));
      putRangeUnits(layer, obs.rangeUnits);
    }
  }

  void putPose(const Pose3D& p) {
    begin("mrpt::poses::CPose3D", 3);
    put(p.x()), put(p.y()), put(p.z());
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) put(p.rotation()(r, c));
    end();
  }
  /// TCamera v4 (read by MRPT 2.0.0-beta on) when it says everything: readers take a v4 camera
  /// as plumb_bob named "camera1", so that also holds for a rectified camera (model none) with
  /// zero coefficients.
  /// Otherwise v6 (MRPT 2.4.0 on), which carries the model and the name, rather than a camera
  /// that would come back with another distortion model.
  void putCamera(const TCamera& cam) {
    const bool zero = std::all_of(cam.dist.begin(), cam.dist.end(), [](double d) { return d == 0.0; });
    const bool v4_says_all =
        cam.cameraName == TCamera{}.cameraName && (cam.distortion == DistortionModel::plumb_bob || (cam.distortion == DistortionModel::none && zero));
    begin("mrpt::img::TCamera", v4_says_all ? 4 : 6);
    put(cam.focalLengthMeters);
    for (double d : cam.dist) put(d);
    put(cam.fx), put(cam.fy), put(cam.cx), put(cam.cy);
    put<std::uint32_t>(cam.nrows), put<std::uint32_t>(cam.ncols);
    if (!v4_says_all) {
      putString(cam.cameraName);
      put<std::uint8_t>(static_cast<std::uint8_t>(cam.distortion));
    }
    end();
  }
  void putImage(const cv::Mat& img, const std::string& external) {
    begin("mrpt::img::CImage", 9);
    putBool(!external.empty());
    if (!external.empty()) {
      putString(external);
      return end();
    }
    const bool colour = img.channels() >= 3;
    buf.push_back(colour ? 1 : 0);
    if (colour) {
      cv::Mat bgr = img;
      if (img.type() == CV_8UC4) bgr = bgrOf(img);
      if (bgr.type() != CV_8UC3) throw FileError(path, "colour images must be 8-bit BGR or BGRA to be written");
      // Negative dimensions: raw BGR rows follow (MRPT ≥ 1.5 with JPEG disabled).
      put<std::int32_t>(-bgr.cols), put<std::int32_t>(-bgr.rows);
      for (int r = 0; r < bgr.rows; ++r) putBytes(bgr.ptr(r), std::size_t(bgr.cols) * 3);
      return end();
    }
    if (img.type() != CV_8UC1 && img.type() != CV_16UC1) throw FileError(path, "grey images must be 8 or 16 bit to be written");
    const std::size_t bpp = img.type() == CV_16UC1 ? 2 : 1;
    put<std::int32_t>(img.cols), put<std::int32_t>(img.rows), put<std::int32_t>(0);
    put<std::int32_t>(static_cast<std::int32_t>(std::size_t(img.cols) * std::size_t(img.rows) * bpp));
    put<std::int32_t>(bpp == 2 ? 2 : 0);  // pixel depth: 8U or 16U
    putBool(false);                       // not zipped (MRPT 2.x cannot read zipped grey)
    for (int r = 0; r < img.rows; ++r) putBytes(img.ptr(r), std::size_t(img.cols) * bpp);
    end();
  }
};

RawlogWriter::RawlogWriter(const std::string& path, const std::string& comment) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->tmp = path + ".tmp." + std::to_string(::getpid());
  impl_->gz = gzopen(impl_->tmp.c_str(), "wb1");
  if (!impl_->gz) throw FileError(path, "cannot create the rawlog (is the folder writable?)");
  if (!comment.empty()) {
    // Version 0 (text, timestamp): MRPT up to 2.11.11, 2.5.8 included, reads no other, and every
    // later MRPT reads it too.
    impl_->begin("mrpt::obs::CObservationComment", 0);
    impl_->putString(comment);
    impl_->put<std::uint64_t>(0);
    impl_->end();
    impl_->flush();
  }
}

RawlogWriter::~RawlogWriter() {
  if (impl_->gz) {
    gzclose(impl_->gz);
    std::error_code ec;
    std::filesystem::remove(impl_->tmp, ec);
  }
}

void RawlogWriter::write(const Observation3DRangeScan& obs) {
  Impl& w = *impl_;
  const std::size_t n = obs.points3D_x.size();
  w.begin("mrpt::obs::CObservation3DRangeScan", 10);
  w.put(obs.maxRange);
  w.putPose(obs.sensorPose);
  w.putBool(obs.hasPoints3D);
  if (obs.hasPoints3D) {
    w.put<std::uint32_t>(static_cast<std::uint32_t>(n));
    w.putBytes(obs.points3D_x.data(), n * 4);
    w.putBytes(obs.points3D_y.data(), n * 4);
    w.putBytes(obs.points3D_z.data(), n * 4);
    const bool idx = obs.points3D_idxs_x.size() == n && obs.points3D_idxs_y.size() == n;
    const std::vector<std::uint16_t> zeros(idx ? 0 : n, 0);
    w.putBytes(idx ? obs.points3D_idxs_x.data() : zeros.data(), n * 2);
    w.putBytes(idx ? obs.points3D_idxs_y.data() : zeros.data(), n * 2);
  }
  w.putBool(obs.hasRangeImage);
  w.put(obs.rangeUnits);
  if (obs.hasRangeImage) {
    const RangeImage& R = obs.rangeImage;
    w.put<std::uint32_t>(static_cast<std::uint32_t>(R.rows())), w.put<std::uint32_t>(static_cast<std::uint32_t>(R.cols()));
    w.putRangeUnits(R, obs.rangeUnits);
  }
  w.putBool(obs.hasIntensityImage);
  if (obs.hasIntensityImage) {
    w.putImage(obs.intensityImage, obs.intensityImage_isExternallyStored() ? obs.intensityImage_getExternalStorageFile() : "");
  }
  w.putBool(obs.hasConfidenceImage);
  if (obs.hasConfidenceImage) {
    w.putImage(obs.confidenceImage, obs.confidenceImage_isExternallyStored() ? obs.confidenceImage_getExternalStorageFile() : "");
  }
  w.putCamera(obs.cameraParams);
  w.putCamera(obs.cameraParamsIntensity);
  w.putPose(obs.relativePoseIntensityWRTDepth);
  w.put(obs.stdError);
  w.put<std::uint64_t>(obs.timestamp);
  w.putString(obs.sensorLabel);
  w.putBool(obs.points3D_isExternallyStored());
  w.putString(obs.points3D_getExternalStorageFile());
  w.putBool(obs.rangeImage_isExternallyStored());
  w.putString(obs.rangeImage_getExternalStorageFile());
  w.putBool(obs.range_is_depth);
  w.put<std::int8_t>(obs.intensityImageChannel == IntensityChannel::infrared ? 1 : 0);
  w.putBool(obs.hasPixelLabels());
  if (obs.pixelLabels) w.putPixelLabels(*obs.pixelLabels);
  w.putLayers(obs);
  w.end();
  w.flush();
}

void RawlogWriter::close() {
  Impl& w = *impl_;
  if (!w.gz) return;
  w.flush();
  const int rc = gzclose(w.gz);
  w.gz = nullptr;
  std::error_code ec;
  if (rc != Z_OK) {
    std::filesystem::remove(w.tmp, ec);
    throw FileError(w.path, "could not finish the gzip stream");
  }
  std::filesystem::rename(w.tmp, w.path, ec);
  if (ec) {
    std::filesystem::remove(w.tmp, ec);
    throw FileError(w.path, "cannot move the rawlog into place");
  }
}

}  // namespace rangemap::io
