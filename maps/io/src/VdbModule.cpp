#include "VdbModule.h"

#include "ModuleLoader.h"

#include <rangemap/files/FileError.h>

namespace rangemap::io::detail {

const VdbModuleApi& vdbModule(const std::string& path) {
  static const LoadedModule loaded = loadModule({"librangemap_vdb.so", "OpenVDB's module", "RANGEMAP_VDB_MODULE", kVdbModuleEntry,
                                                 kVdbModuleVersion, RANGEMAP_VDB_MODULE_BUILD_PATH, RANGEMAP_VDB_MODULE_INSTALL_PATH});
  if (!loaded.api) throw FileError(path, loaded.failure);
  return *static_cast<const VdbModuleApi*>(loaded.api);
}

}  // namespace rangemap::io::detail
