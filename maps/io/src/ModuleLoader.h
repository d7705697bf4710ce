#pragma once

#include <string>

// Finding and loading a module of maps_io (a shared object loaded with dlopen on first use, so
// that the libraries it links are not loaded, relocated and initialised at every program's
// start-up): OpenVDB's half of .vdb files (VdbModule.h) and OpenCV imgproc's drawing of the
// previews (PreviewModule.h).

namespace rangemap::io::detail {

/// Where a module is and what it exports.
struct ModuleSpec {
  const char* file;          // "librangemap_vdb.so"
  const char* what;          // "OpenVDB's module", for messages
  const char* env;           // a variable that may name the module's path
  const char* entry;         // its one exported symbol: a function returning its interface
  int version;               // the interface's version, the first int of what the entry returns
  const char* build_path;    // where the build tree puts it
  const char* install_path;  // where install() puts it
};

/// A loaded module's interface, or why there is none.
struct LoadedModule {
  const void* api = nullptr;
  std::string failure;
};

/// Looks in spec.env's path, beside the program or library that holds this code (and in its
/// ../lib/rangemap), in the build tree and in the install prefix; loads the first that exists.
LoadedModule loadModule(const ModuleSpec& spec);

}  // namespace rangemap::io::detail
