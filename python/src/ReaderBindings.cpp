#include "Arrays.h"
#include "Bindings.h"
#include "KeywordInit.h"

#include <rangemap/observation/io/KittiSequence.h>
#include <rangemap/observation/io/RawlogReader.h>
#include <rangemap/observation/io/RawlogWriter.h>
#include <rangemap/observation/io/ScanGraphReader.h>
#include <rangemap/observation/io/ScanLogReader.h>
#include <rangemap/observation/io/Trajectory.h>
#include <rangemap/observation/io/TumRgbdFolder.h>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <optional>
#include <variant>

namespace rangemap::python {
namespace {

/// Frame k of a reader, Python-style: negative k counts from the end; IndexError outside.
template <class Reader>
std::shared_ptr<Observation3DRangeScan> frameAt(const Reader& reader, py::ssize_t k) {
  const auto n = static_cast<py::ssize_t>(reader.size());
  if (k < 0) k += n;
  if (k < 0 || k >= n) throw py::index_error("frame " + std::to_string(k) + " of " + std::to_string(n));
  py::gil_scoped_release unlocked;
  return reader.load(static_cast<std::size_t>(k));
}

/// Iterates a reader's frames in order, loading each when it is reached.
template <class Reader>
struct FrameIterator {
  py::object reader;  // keeps the reader alive
  std::size_t next = 0;
};

template <class Reader>
void bindFrameAccess(py::class_<Reader>& c, py::module_& io, const char* iterator_name) {
  py::class_<FrameIterator<Reader>>(io, iterator_name, "Iterates the frames in order, loading each when it is reached.")
      .def("__iter__", [](FrameIterator<Reader>& it) -> FrameIterator<Reader>& { return it; }, "The iterator itself.")
      .def(
          "__next__",
          [](FrameIterator<Reader>& it) {
            const auto& reader = it.reader.template cast<const Reader&>();
            if (it.next >= reader.size()) throw py::stop_iteration();
            return frameAt(reader, static_cast<py::ssize_t>(it.next++));
          },
          "The next frame as an Observation3DRangeScan.");
  c.def("__len__", &Reader::size, "The number of frames.")
      .def("size", &Reader::size, "The number of frames.")
      .def("__getitem__", &frameAt<Reader>, py::arg("k"), "Frame k as an Observation3DRangeScan (its files read now).")
      .def("load", &frameAt<Reader>, py::arg("k"), "Frame k as an Observation3DRangeScan (FileError naming a missing or bad file).")
      .def(
          "__iter__", [](const py::object& self) { return FrameIterator<Reader>{self}; }, "Iterates the frames in order.")
      .def("timestamp", &Reader::timestamp, py::arg("k"), "Frame k's time (seconds).");
}

void bindTum(py::module_& io) {
  py::class_<io::TumRgbdOptions>(io, "TumRgbdOptions", "How a TUM RGB-D folder is read.")
      .def(keywordInit<io::TumRgbdOptions>(), "Any field as a keyword.")
      .def_readwrite("camera", &io::TumRgbdOptions::camera, "Depth intrinsics; None: TUM's published freiburg1/2/3 values.")
      .def_readwrite("depth_factor", &io::TumRgbdOptions::depth_factor, "Depth image units per metre (TUM: 5000).")
      .def_readwrite("colour", &io::TumRgbdOptions::colour, "Attach the colour frame closest in time.")
      .def_readwrite("max_colour_dt", &io::TumRgbdOptions::max_colour_dt, "Seconds; a colour frame farther away is not attached.");
  py::class_<io::TumRgbdFolder> c(io, "TumRgbdFolder",
                                  "A TUM RGB-D sequence folder (depth.txt, rgb.txt, groundtruth.txt, PNGs); frames are the rows of "
                                  "depth.txt. sensorPose is the inverse optical rotation, so a TUM pose as robotPose is TUM's convention.");
  c.def(py::init<const std::string&, const io::TumRgbdOptions&>(), py::arg("folder"), py::arg("options") = io::TumRgbdOptions{},
        "Reads the index files (FileError naming the file and line on a malformed one).")
      .def_static("looksLike", &io::TumRgbdFolder::looksLike, py::arg("folder"), "True when the folder has a depth.txt.")
      .def("depthFile", &io::TumRgbdFolder::depthFile, py::arg("k"), "Frame k's depth PNG, relative to the folder.")
      .def_property_readonly("camera", &io::TumRgbdFolder::camera, "The depth camera's intrinsics.")
      .def("groundTruth", &io::TumRgbdFolder::groundTruth, "groundtruth.txt as a Trajectory, or None.")
      .def_property_readonly("folder", &io::TumRgbdFolder::folder, "The folder.")
      .def_static("publishedCamera", &io::TumRgbdFolder::publishedCamera, py::arg("name"),
                  "TUM's published intrinsics of the freiburgN camera a name mentions, or None.");
  bindFrameAccess(c, io, "TumFrameIterator");
}

void bindKitti(py::module_& io) {
  py::class_<io::KittiSequence> c(io, "KittiSequence",
                                  "A KITTI odometry sequence folder (velodyne/*.bin, times.txt, calib.txt): LiDAR scans as 3D "
                                  "points with reflectance in the Velodyne frame.");
  c.def(py::init<const std::string&>(), py::arg("folder"), "Reads the folder's index (FileError on a malformed file).")
      .def_static("looksLike", &io::KittiSequence::looksLike, py::arg("folder"), "True when the folder has velodyne/ and times.txt.")
      .def("frameIndex", &io::KittiSequence::frameIndex, py::arg("k"), "The KITTI frame index of the k-th scan here.")
      .def("times", &io::KittiSequence::times, "times.txt (seconds).")
      .def("veloToCam0", &io::KittiSequence::veloToCam0, "Tr, the Velodyne → cam0 transform from calib.txt.")
      .def("lidarPoses", &io::KittiSequence::lidarPoses, py::arg("poses_file"),
           "KITTI ground-truth cam0 poses as LiDAR poses Tr⁻¹·P·Tr, at times.txt's timestamps.")
      .def("defaultPosesFile", &io::KittiSequence::defaultPosesFile, "<folder>/../../poses/<NN>.txt.");
  bindFrameAccess(c, io, "KittiFrameIterator");
}

py::object stopOf(const io::RawlogReader& r) {
  if (!r.stopped()) return py::none();
  const io::RawlogStop& s = *r.stopped();
  py::dict d;
  d["class_name"] = s.class_name, d["offset"] = s.offset, d["observations_read"] = s.observations_read, d["message"] = s.message;
  return d;
}

/// Iterates a rawlog's observations of every kind with the odometry so far.
struct RawlogEntries {
  io::RawlogReader* reader;
  py::object owner;  // keeps the reader alive
};

/// A rawlog observation as Python takes it: a 3D or 2D scan as it is, a Velodyne or rotating
/// scan as the 3D scan of its points (made here, without the GIL); nullptr for a rotating scan
/// that cannot be projected.
std::variant<std::shared_ptr<Observation3DRangeScan>, std::shared_ptr<Observation2DRangeScan>> pythonObservation(
    io::RawlogObservation obs) {
  if (auto* planar = std::get_if<std::shared_ptr<Observation2DRangeScan>>(&obs)) return *planar;
  if (auto* velodyne = std::get_if<std::shared_ptr<ObservationVelodyneScan>>(&obs)) {
    return std::make_shared<Observation3DRangeScan>((*velodyne)->toRangeScan3D());
  }
  if (auto* rotating = std::get_if<std::shared_ptr<ObservationRotatingScan>>(&obs)) {
    if (!(*rotating)->canProject()) return std::shared_ptr<Observation3DRangeScan>();
    return std::make_shared<Observation3DRangeScan>((*rotating)->toRangeScan3D());
  }
  return std::get<std::shared_ptr<Observation3DRangeScan>>(std::move(obs));
}

py::tuple nextEntry(RawlogEntries& e) {
  for (;;) {
    std::optional<io::RawlogEntry> entry;
    std::variant<std::shared_ptr<Observation3DRangeScan>, std::shared_ptr<Observation2DRangeScan>> obs;
    {
      py::gil_scoped_release unlocked;
      entry = e.reader->nextEntry();
      if (entry) obs = pythonObservation(std::move(entry->observation));
    }
    if (!entry) throw py::stop_iteration();
    const bool unprojectable = std::holds_alternative<std::shared_ptr<Observation3DRangeScan>>(obs) &&
                               !std::get<std::shared_ptr<Observation3DRangeScan>>(obs);
    if (unprojectable) continue;
    return py::make_tuple(py::cast(obs), entry->odometry ? py::cast(*entry->odometry) : py::none());
  }
}

void bindRawlogEntries(py::module_& io) {
  py::class_<RawlogEntries>(io, "RawlogEntries", "Iterates a rawlog's observations of every kind; see RawlogReader.entries().")
      .def("__iter__", [](RawlogEntries& e) -> RawlogEntries& { return e; }, "The iterator itself.")
      .def("__next__", &nextEntry,
           "The next (observation, odometry) pair (FileError naming the file and byte offset on corrupt data).");
}

/// A reader as a Python iterator of what its next() gives (an optional, or a pointer, empty at
/// the end), read with the GIL released.
template <class T>
T taken(std::optional<T>& item) { return std::move(*item); }
template <class T>
std::shared_ptr<T> taken(std::shared_ptr<T>& item) { return item; }

template <class Reader>
void bindAsIterator(py::class_<Reader>& c, const char* next_doc) {
  c.def("__iter__", [](Reader& r) -> Reader& { return r; }, "The reader itself.")
      .def(
          "__next__",
          [](Reader& r) {
            decltype(r.next()) item;
            {
              py::gil_scoped_release unlocked;
              item = r.next();
            }
            if (!item) throw py::stop_iteration();
            return taken(item);
          },
          next_doc);
}

void bindRawlogs(py::module_& io) {
  bindRawlogEntries(io);
  py::class_<io::RawlogReader> rawlog(io, "RawlogReader",
                                      "Reads an MRPT .rawlog (plain, gzip or zstd) one CObservation3DRangeScan at a time; iterate it.");
  rawlog.def(py::init<const std::string&>(), py::arg("path"), "Opens the rawlog (FileError naming the file).");
  bindAsIterator(rawlog, "The next 3D range scan (FileError naming the file and byte offset on corrupt data).");
  rawlog.def(
          "entries", [](py::object self) { return RawlogEntries{&self.cast<io::RawlogReader&>(), self}; },
          "Iterates the rest of the rawlog's observations of every kind as (observation, odometry): an "
          "Observation3DRangeScan or an Observation2DRangeScan as read, a Velodyne or rotating scan as the "
          "Observation3DRangeScan of its points (a rotating scan that cannot be projected is stepped over); odometry is "
          "the robot's dead-reckoned Pose3D so far (the rawlog's actions composed, or its odometry observations), None "
          "before the first. Shares the reader's position with iterating the reader itself.")
      .def("observationsRead", &io::RawlogReader::observationsRead, "Observations read so far.")
      .def("skipped", &io::RawlogReader::skipped, "Other objects stepped over, by class.")
      .def("stopped", &stopOf, "None, or where and why reading stopped early (a class it cannot step over).")
      .def("comment", &io::RawlogReader::comment, "The rawlog's CObservationComment text.")
      .def("imagesDirectory", &io::RawlogReader::imagesDirectory, "Where external images are looked up.")
      .def("path", &io::RawlogReader::path, "The rawlog's path.");
  py::class_<io::RawlogWriter>(io, "RawlogWriter",
                               "Writes an MRPT 2.x rawlog (gzip) that MRPT 2.5.8 reads; the file appears on close() only.")
      .def(py::init<const std::string&, const std::string&>(), py::arg("path"), py::arg("comment") = "", "Starts a rawlog.")
      .def("write", &io::RawlogWriter::write, py::arg("obs"), "Appends one observation.")
      .def("close", &io::RawlogWriter::close, "Finishes the file and moves it into place.")
      .def("__enter__", [](io::RawlogWriter& w) -> io::RawlogWriter& { return w; }, "The writer itself.")
      .def(
          "__exit__",
          [](io::RawlogWriter& w, const py::object& type, const py::object&, const py::object&) {
            if (type.is_none()) w.close();  // after an exception the old file stays where it was
          },
          "Closes the writer unless an exception is propagating.");
}

void bindScanGraphs(py::module_& io) {
  py::class_<io::ScanGraphNode>(io, "ScanGraphNode", "A node of an OctoMap scan graph: a cloud in the node's frame and the node's pose.")
      .def_readonly("id", &io::ScanGraphNode::id, "The node's id.")
      .def_property_readonly(
          "points", [](const io::ScanGraphNode& n) { return arrayOfVectors<float>(n.points); }, "N×3 float32, in the node's frame.")
      .def_readonly("translation", &io::ScanGraphNode::translation, "The pose's translation (float32 x, y, z).")
      .def_readonly("rotation", &io::ScanGraphNode::rotation, "The pose's quaternion, octomath's order: u (scalar), x, y, z.")
      .def(
          "toWorldFrame",
          [](const io::ScanGraphNode& node, bool points_global) {
            std::vector<Eigen::Vector3f> world;
            const Eigen::Vector3f origin = io::toWorldFrameAsGraph2tree(node, world, points_global);
            return py::make_tuple(arrayOfVectors<float>(world), origin);
          },
          py::arg("points_global") = false,
          "(points, origin): the world-frame points (N×3 float32) and sensor origin exactly as OctoMap's graph2tree "
          "computes them (octomath's float arithmetic); points_global is graph2tree's -g. Insert them with "
          "insertPointCloud(points, origin) for graph2tree's tree.");
  py::class_<io::ScanGraphReader> graph(io, "ScanGraphReader",
                                        "Reads an OctoMap scan graph (.graph, plain, gzip or zstd) one node at a time; iterate it.");
  graph.def(py::init<std::string>(), py::arg("path"), "Opens the graph (FileError naming the file).");
  bindAsIterator(graph, "The next node (FileError naming the file and byte offset on damaged data).");
  graph.def("__len__", &io::ScanGraphReader::size, "The node count the file declares.")
      .def("edges", &io::ScanGraphReader::edges, "The edge count, once every node is read.")
      .def("path", &io::ScanGraphReader::path, "The graph's path.");
  py::class_<io::ScanLogReader> log(io, "ScanLogReader",
                                    "Reads OctoMap's plain-text scan log (log2graph's input: 'NODE x y z roll pitch yaw' lines, "
                                    "each followed by its points' 'x y z' lines; plain, gzip or zstd) one node at a time, as "
                                    "ScanGraph::readPlainASCII reads it; iterate it. Its nodes are ScanGraphNodes.");
  log.def(py::init<std::string>(), py::arg("path"), "Opens the log (FileError naming the file).");
  bindAsIterator(log, "The next node (FileError naming the file and line on a malformed line).");
  log.def("nodesRead", &io::ScanLogReader::nodesRead, "The nodes returned so far.")
      .def("path", &io::ScanLogReader::path, "The log's path.")
      .def_static("looksLike", &io::ScanLogReader::looksLike, py::arg("path"),
                  "Whether the file's first line OctoMap would not skip is a NODE line.");
}

void bindTrajectory(py::module_& io) {
  py::enum_<io::TrajectoryFormat>(io, "TrajectoryFormat", "Trajectory file formats.")
      .value("detect", io::TrajectoryFormat::detect)
      .value("tum", io::TrajectoryFormat::tum)
      .value("kitti", io::TrajectoryFormat::kitti);
  py::class_<io::Trajectory>(io, "Trajectory", "Poses at increasing times, looked up at any time by interpolation (SLERP).")
      .def(py::init([](const std::vector<std::pair<double, Pose3D>>& poses) {
             std::vector<io::StampedPose> stamped;
             for (const auto& [t, p] : poses) stamped.push_back({t, p});
             return io::Trajectory(std::move(stamped));
           }),
           py::arg("poses") = std::vector<std::pair<double, Pose3D>>{}, "From (time, Pose3D) pairs at increasing times.")
      .def_static(
          "load",
          [](const std::string& path, io::TrajectoryFormat format, const std::optional<std::vector<double>>& kitti_times) {
            return io::Trajectory::load(path, format, kitti_times ? &*kitti_times : nullptr);
          },
          py::arg("path"), py::arg("format") = io::TrajectoryFormat::detect, py::arg("kitti_times") = py::none(), "Reads a TUM or KITTI trajectory (FileError naming the file and line).")
      .def("at", [](const io::Trajectory& t, double time, double max_gap) { return t.at(time, max_gap); }, py::arg("t"),
           py::arg("max_gap") = 0.1, "The pose at time t, or None outside the trajectory or across a gap longer than max_gap.")
      .def(
          "poses",
          [](const io::Trajectory& t) {
            std::vector<std::pair<double, Pose3D>> out;
            for (const auto& s : t.poses()) out.emplace_back(s.time, s.pose);
            return out;
          },
          "The (time, Pose3D) samples.")
      .def(
          "times",
          [](const io::Trajectory& t) {
            py::array_t<double> out(static_cast<py::ssize_t>(t.size()));
            for (std::size_t i = 0; i < t.size(); ++i) out.mutable_data()[i] = t.poses()[i].time;
            return out;
          },
          "The sample times (float64).")
      .def("__len__", &io::Trajectory::size, "The number of samples.")
      .def("warnings", &io::Trajectory::warnings, "What loading normalised (e.g. non-unit quaternions).")
      .def("format", &io::Trajectory::format, "The file's format.")
      .def("composedWith", &io::Trajectory::composedWith, py::arg("offset"), "Each pose ⊕ offset.");
}

}  // namespace

void bindReaders(py::module_& io) {
  bindTrajectory(io);
  bindTum(io);
  bindKitti(io);
  bindRawlogs(io);
  bindScanGraphs(io);
}

}  // namespace rangemap::python
