#include "VdbModule.h"

#include <rangemap/files/FileError.h>

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <vector>

// Finding and loading librangemap_vdb.so (VdbModule.h), once per process.

namespace rangemap::io::detail {
namespace {

constexpr const char* kModuleFile = "librangemap_vdb.so";

/// The folder of the program or shared library this code was linked into.
std::filesystem::path folderOfThisCode() {
  Dl_info info{};
  const bool found = ::dladdr(reinterpret_cast<void*>(&vdbModule), &info) != 0 && info.dli_fname;
  // For code in the main program dladdr names no file (an empty name, or argv[0] as typed):
  // the kernel knows the program's own.
  const bool absolute = found && std::filesystem::path(info.dli_fname).is_absolute();
  std::error_code ec;
  const std::filesystem::path file = std::filesystem::canonical(absolute ? info.dli_fname : "/proc/self/exe", ec);
  return ec ? std::filesystem::path{} : file.parent_path();
}

std::vector<std::string> candidates() {
  std::vector<std::string> paths;
  if (const char* env = std::getenv("RANGEMAP_VDB_MODULE"); env && *env) paths.emplace_back(env);
  if (const std::filesystem::path here = folderOfThisCode(); !here.empty()) {
    paths.push_back((here / kModuleFile).string());
    paths.push_back((here / ".." / "lib" / "rangemap" / kModuleFile).lexically_normal().string());
  }
  paths.emplace_back(RANGEMAP_VDB_MODULE_BUILD_PATH);
  paths.emplace_back(RANGEMAP_VDB_MODULE_INSTALL_PATH);
  return paths;
}

struct Loaded {
  const VdbModuleApi* api = nullptr;
  std::string failure;
};

Loaded load() {
  Loaded out;
  std::string tried;
  for (const std::string& path : candidates()) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
      tried += (tried.empty() ? "" : ", ") + path;
      continue;
    }
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      out.failure = "cannot load OpenVDB's module " + path + ": " + ::dlerror();
      return out;
    }
    const auto entry = reinterpret_cast<VdbModuleEntry>(::dlsym(handle, kVdbModuleEntry));
    const VdbModuleApi* api = entry ? entry() : nullptr;
    if (!api || api->version != kVdbModuleVersion) {
      out.failure = "OpenVDB's module " + path + " is of another rangemap build (interface version mismatch)";
      return out;
    }
    out.api = api;
    return out;
  }
  out.failure = std::string("needs OpenVDB's module ") + kModuleFile + ", found nowhere (looked at " + tried +
                "; RANGEMAP_VDB_MODULE may name it)";
  return out;
}

}  // namespace

const VdbModuleApi& vdbModule(const std::string& path) {
  static std::once_flag once;
  static Loaded loaded;
  std::call_once(once, [] { loaded = load(); });
  if (!loaded.api) throw FileError(path, loaded.failure);
  return *loaded.api;
}

}  // namespace rangemap::io::detail
