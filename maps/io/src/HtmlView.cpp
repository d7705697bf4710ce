#include <rangemap/maps/io/HtmlView.h>

#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/CompressedInputFile.h>
#include <rangemap/files/FileError.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <span>
#include <tuple>

namespace rangemap::io {

extern const char* const kHtmlViewScript;  // html/view.js, embedded by the build (HtmlViewScript.cpp)

namespace {

std::uint64_t voxelsIn(const ViewCell& c) { return std::uint64_t{1} << (3 * c.level); }

/// The cells merged into cubes of level `level` (cells already at least that big stay).
/// Colours of merged cells are averaged.
void mergeToLevel(std::vector<ViewCell>& cells, std::vector<RGB8>& colours, int level) {
  std::map<std::tuple<int, int, int, int>, std::pair<std::size_t, std::array<unsigned, 4>>> merged;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const ViewCell& c = cells[i];
    const int l = std::max(level, c.level);
    // Arithmetic shifts: floor division by 2^l, also for negative indices.
    const VoxelIndex first((c.first.x() >> l) * (1 << l), (c.first.y() >> l) * (1 << l), (c.first.z() >> l) * (1 << l));
    auto& [order, sum] = merged.try_emplace({first.x(), first.y(), first.z(), l}, merged.size(), std::array<unsigned, 4>{}).first->second;
    if (!colours.empty()) sum[0] += colours[i].r, sum[1] += colours[i].g, sum[2] += colours[i].b;
    ++sum[3];
  }
  std::vector<ViewCell> out(merged.size());
  std::vector<RGB8> out_colours(colours.empty() ? 0 : merged.size());
  for (const auto& [key, value] : merged) {
    const auto& [order, sum] = value;
    out[order] = {VoxelIndex(std::get<0>(key), std::get<1>(key), std::get<2>(key)), std::get<3>(key)};
    if (!colours.empty()) out_colours[order] = {std::uint8_t(sum[0] / sum[3]), std::uint8_t(sum[1] / sum[3]), std::uint8_t(sum[2] / sum[3])};
  }
  cells = std::move(out);
  colours = std::move(out_colours);
}

/// The lowest level at which the cells fit the budget (0: as they are).
int fitToBudget(std::vector<ViewCell>& cells, std::vector<RGB8>& colours, std::size_t budget) {
  int level = 0;
  while (cells.size() > budget && level < 16) mergeToLevel(cells, colours, ++level);
  return level;
}

std::string base64(std::span<const std::uint8_t> bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t n = std::uint32_t(bytes[i]) << 16 | (i + 1 < bytes.size() ? std::uint32_t(bytes[i + 1]) << 8 : 0) |
                            (i + 2 < bytes.size() ? bytes[i + 2] : 0);
    out += kAlphabet[n >> 18 & 63];
    out += kAlphabet[n >> 12 & 63];
    out += i + 1 < bytes.size() ? kAlphabet[n >> 6 & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[n & 63] : '=';
  }
  return out;
}

/// {"index": base64 Int32 x y z…, "level": base64 Uint8…}
std::string cellsJson(const std::vector<ViewCell>& cells) {
  std::vector<std::int32_t> index;
  std::vector<std::uint8_t> level;
  for (const ViewCell& c : cells) {
    index.insert(index.end(), {c.first.x(), c.first.y(), c.first.z()});
    level.push_back(static_cast<std::uint8_t>(c.level));
  }
  return "{\"index\":\"" + base64({reinterpret_cast<const std::uint8_t*>(index.data()), index.size() * 4}) + "\",\"level\":\"" +
         base64(level) + "\"";
}

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20 || ch == '<') {  // '<' too: no "</script>" can end the data block
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", std::isfinite(v) ? v : 0.0);
  return buf;
}

std::string viewData(const MapView& view, const HtmlViewOptions& options) {
  std::uint64_t voxels = 0;
  for (const ViewCell& c : view.occupied) voxels += voxelsIn(c);
  std::vector<ViewCell> occupied = view.occupied, free = view.free;
  std::vector<RGB8> colours = view.colours, no_colours;
  const int level = fitToBudget(occupied, colours, options.voxel_budget);
  fitToBudget(free, no_colours, options.voxel_budget);
  std::string js = "window.RANGEMAP_VIEW={\"resolution\":" + number(view.resolution) + ",\"origin\":[" + number(view.origin.x()) + "," +
                   number(view.origin.y()) + "," + number(view.origin.z()) + "],\"voxels\":" + std::to_string(voxels) +
                   ",\"budget\":" + std::to_string(options.voxel_budget) + ",\"level\":" + std::to_string(level) + ",\"occupied\":" + cellsJson(occupied);
  if (!colours.empty()) js += ",\"rgb\":\"" + base64({reinterpret_cast<const std::uint8_t*>(colours.data()), colours.size() * 3}) + "\"";
  js += "},\"free\":" + cellsJson(free) + "},\"trajectory\":[";
  for (std::size_t i = 0; i < view.trajectory.size(); ++i) {
    const Eigen::Vector3d& p = view.trajectory[i];
    js += (i ? ",[" : "[") + number(p.x()) + "," + number(p.y()) + "," + number(p.z()) + "]";
  }
  js += "],\"statistics\":[";
  for (std::size_t i = 0; i < view.statistics.size(); ++i) {
    js += (i ? ",[" : "[") + jsonString(view.statistics[i].first) + "," + jsonString(view.statistics[i].second) + "]";
  }
  return js + "]};";
}

std::string threeJsFile(const HtmlViewOptions& options, const std::string& relative, const std::string& path) {
  std::string dir = options.three_js_dir;
  if (dir.empty()) dir = std::getenv("RANGEMAP_THREE_JS") ? std::getenv("RANGEMAP_THREE_JS") : "/usr/share/javascript/three";
  const std::string file = (std::filesystem::path(dir) / relative).string();
  if (!std::filesystem::exists(file)) {
    throw FileError(path, "cannot embed three.js: " + file + " not found (Debian: apt-get install libjs-three, or set RANGEMAP_THREE_JS)");
  }
  return readAllBytes(file);
}

constexpr const char* kPageHead = R"(<!doctype html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1">
<title>)";

constexpr const char* kPageStyle = R"(</title>
<style>
html, body { margin: 0; height: 100%; overflow: hidden; font: 13px/1.4 sans-serif; }
#canvas { position: absolute; inset: 0; }
#panel { position: absolute; top: 10px; left: 10px; background: rgba(255,255,255,0.9); padding: 8px 10px;
         border-radius: 6px; box-shadow: 0 1px 4px rgba(0,0,0,0.25); max-width: 360px; }
#panel table { border-collapse: collapse; margin: 4px 0; }
#panel td { padding: 1px 6px 1px 0; vertical-align: top; word-break: break-all; }
#panel td:first-child { color: #555; white-space: nowrap; word-break: normal; }
#panel button { margin: 2px 4px 2px 0; }
</style></head>
<body><div id="canvas"></div>
<div id="panel"><b>rangemap</b> <span id="shown"></span>
<table id="stats"></table>
<button id="colour">colour: height (c)</button><button id="trajectory">trajectory (t)</button><button id="free">free space (f)</button><br>
<input id="height" type="range" style="width: 200px"> <span id="slice-label"></span>
<div style="color:#777">drag: orbit · right-drag: pan · wheel: zoom · grid: 1 m</div></div>
)";

}  // namespace

void writeHtmlView(const MapView& view, const std::string& path, const HtmlViewOptions& options) {
  std::string page = kPageHead + jsonString(options.title).substr(1, jsonString(options.title).size() - 2) + kPageStyle;
  page += "<script>" + viewData(view, options) + "</script>\n";
  page += "<script>" + threeJsFile(options, "three.min.js", path) + "</script>\n";
  page += "<script>" + threeJsFile(options, "examples/js/controls/OrbitControls.js", path) + "</script>\n";
  page += std::string("<script>") + kHtmlViewScript + "</script>\n</body></html>\n";
  writeFileAtomically(path, std::span(reinterpret_cast<const std::uint8_t*>(page.data()), page.size()));
}

}  // namespace rangemap::io
