#include "ModuleLoader.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <vector>

namespace rangemap::io::detail {
namespace {

/// The folder of the program or shared library this code was linked into.
std::filesystem::path folderOfThisCode() {
  Dl_info info{};
  const bool found = ::dladdr(reinterpret_cast<void*>(&loadModule), &info) != 0 && info.dli_fname;
  // For code in the main program dladdr names no file (an empty name, or argv[0] as typed):
  // the kernel knows the program's own.
  const bool absolute = found && std::filesystem::path(info.dli_fname).is_absolute();
  std::error_code ec;
  const std::filesystem::path file = std::filesystem::canonical(absolute ? info.dli_fname : "/proc/self/exe", ec);
  return ec ? std::filesystem::path{} : file.parent_path();
}

std::vector<std::string> candidates(const ModuleSpec& spec) {
  std::vector<std::string> paths;
  if (const char* env = std::getenv(spec.env); env && *env) paths.emplace_back(env);
  if (const std::filesystem::path here = folderOfThisCode(); !here.empty()) {
    paths.push_back((here / spec.file).string());
    paths.push_back((here / ".." / "lib" / "rangemap" / spec.file).lexically_normal().string());
  }
  paths.emplace_back(spec.build_path);
  paths.emplace_back(spec.install_path);
  return paths;
}

}  // namespace

LoadedModule loadModule(const ModuleSpec& spec) {
  using Entry = const void* (*)();
  LoadedModule out;
  std::string tried;
  for (const std::string& path : candidates(spec)) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
      tried += (tried.empty() ? "" : ", ") + path;
      continue;
    }
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      out.failure = std::string("cannot load ") + spec.what + " " + path + ": " + ::dlerror();
      return out;
    }
    const auto entry = reinterpret_cast<Entry>(::dlsym(handle, spec.entry));
    const void* api = entry ? entry() : nullptr;
    if (!api || *static_cast<const int*>(api) != spec.version) {
      out.failure = std::string(spec.what) + " " + path + " is of another rangemap build (interface version mismatch)";
      return out;
    }
    out.api = api;
    return out;
  }
  out.failure = std::string("needs ") + spec.what + " " + spec.file + ", found nowhere (looked at " + tried + "; " +
                spec.env + " may name it)";
  return out;
}

}  // namespace rangemap::io::detail
