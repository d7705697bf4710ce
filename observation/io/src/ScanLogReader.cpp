#include <rangemap/observation/io/ScanLogReader.h>

#include <rangemap/files/FileError.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <string_view>
#include <utility>

// The format is what octomap::ScanGraph::readPlainASCII accepts (ScanGraph.cpp): it decides on a
// line by its first characters ("#", " ", "NODE") and reads the numbers with istream >> float.
namespace rangemap::io {
namespace {

constexpr std::size_t kMaxLine = std::size_t{1} << 20;
constexpr std::size_t kChunk = std::size_t{1} << 16;

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

/// Lines OctoMap's reader passes over (and whitespace-only ones, which it would misread).
bool skipped(std::string_view line) {
  if (line.empty() || line[0] == '#' || line[0] == ' ') return true;
  for (const char c : line) {
    if (!isSpace(c)) return false;
  }
  return true;
}

bool isNodeLine(std::string_view line) { return line.substr(0, 4) == "NODE"; }

/// The first n whitespace-separated numbers of `s` as floats (istream >> float's rounding: the
/// nearest float); the rest of `s` is ignored. `fail` is called with what is wrong.
template <class Fail>
void readFloats(std::string_view s, float* out, int n, Fail&& fail) {
  const char* p = s.data();
  const char* end = p + s.size();
  for (int i = 0; i < n; ++i) {
    while (p < end && isSpace(*p)) ++p;
    if (p == end) fail(std::to_string(n) + " numbers expected, " + std::to_string(i) + " found");
    const char* start = p;
    if (*p == '+' && p + 1 < end && p[1] != '-') ++p;  // istream takes a leading '+', from_chars does not
    const auto [stop, ec] = std::from_chars(p, end, out[i]);
    const char* token_end = start;
    while (token_end < end && !isSpace(*token_end)) ++token_end;
    if (ec == std::errc::result_out_of_range) fail("'" + std::string(start, token_end) + "' is beyond a float's range");
    if (ec != std::errc() || (stop < end && !isSpace(*stop)))
      fail("not a number: '" + std::string(start, token_end) + "'");
    p = stop;
  }
}

}  // namespace

ScanLogReader::ScanLogReader(std::string path) : file_(path) {}

bool ScanLogReader::nextLine(std::string& line) {
  for (;;) {
    const auto newline = static_cast<const char*>(std::memchr(buffer_.data() + begin_, '\n', buffer_.size() - begin_));
    if (newline) {
      const std::size_t n = std::size_t(newline - buffer_.data()) - begin_;
      line.assign(buffer_, begin_, n);
      begin_ += n + 1;
      ++line_;
      return true;
    }
    if (buffer_.size() - begin_ > kMaxLine) {
      throw FileError(file_.path(), "a line longer than 1 MiB (not an OctoMap scan log?)", {}, line_ + 1);
    }
    buffer_.erase(0, begin_);
    begin_ = 0;
    const std::size_t old = buffer_.size();
    buffer_.resize(old + kChunk);
    buffer_.resize(old + file_.read(buffer_.data() + old, kChunk));
    if (buffer_.size() == old) {
      if (buffer_.empty()) return false;
      line.swap(buffer_);  // the last line, without a line end
      buffer_.clear();
      ++line_;
      return true;
    }
  }
}

std::optional<ScanGraphNode> ScanLogReader::next() {
  std::string line;
  while (nextLine(line)) {
    if (skipped(line)) continue;
    auto fail = [&](const std::string& what) { throw FileError(file_.path(), what, {}, line_); };
    if (isNodeLine(line)) {
      std::size_t first_space = 0;
      while (first_space < line.size() && !isSpace(line[first_space])) ++first_space;  // OctoMap skips the first word
      float v[6];
      readFloats(std::string_view(line).substr(first_space), v, 6,
                 [&](const std::string& what) { fail("NODE x y z roll pitch yaw: " + what); });
      for (const float x : v) {
        if (!std::isfinite(x)) fail("the node's pose is not finite");
      }
      ScanGraphNode node;
      node.id = std::uint32_t(nodes_ + (pending_ ? 1 : 0));
      node.translation = Eigen::Vector3f(v[0], v[1], v[2]);
      node.rotation = octomathQuaternionFromEuler(v[3], v[4], v[5]);
      std::optional<ScanGraphNode> done = std::exchange(pending_, std::move(node));
      if (done) {
        ++nodes_;
        return done;
      }
      continue;
    }
    if (!pending_) fail("a point before the first NODE line (not an OctoMap scan log?)");
    float p[3];
    readFloats(line, p, 3, [&](const std::string& what) { fail("a point's x y z: " + what); });
    pending_->points.emplace_back(p[0], p[1], p[2]);
  }
  if (!pending_) return std::nullopt;
  ++nodes_;
  return std::exchange(pending_, std::nullopt);
}

bool ScanLogReader::looksLike(const std::string& path) {
  try {
    ScanLogReader reader(path);
    std::string line;
    while (reader.nextLine(line)) {
      if (!skipped(line)) return isNodeLine(line);
    }
  } catch (const std::exception&) {
  }
  return false;
}

}  // namespace rangemap::io
