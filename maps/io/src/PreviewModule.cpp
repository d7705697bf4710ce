#include "PreviewModule.h"

#include "ModuleLoader.h"

#include <rangemap/files/FileError.h>

namespace rangemap::io::detail {

const PreviewModuleApi& previewModule(const std::string& path) {
  static const LoadedModule loaded =
      loadModule({"librangemap_preview.so", "OpenCV imgproc's preview module", "RANGEMAP_PREVIEW_MODULE", kPreviewModuleEntry,
                  kPreviewModuleVersion, RANGEMAP_PREVIEW_MODULE_BUILD_PATH, RANGEMAP_PREVIEW_MODULE_INSTALL_PATH});
  if (!loaded.api) throw FileError(path, loaded.failure);
  return *static_cast<const PreviewModuleApi*>(loaded.api);
}

}  // namespace rangemap::io::detail
