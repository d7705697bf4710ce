#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace rangemap::app {

/// Outputs are written beside their final names, then renamed together at the end, with the
/// signals blocked; a failure or an interrupt before that removes the temporaries and leaves
/// every existing output as it was.
class OutputCommit {
 public:
  OutputCommit() = default;
  OutputCommit(const OutputCommit&) = delete;
  OutputCommit& operator=(const OutputCommit&) = delete;
  ~OutputCommit();

  /// Where to write `out` until commit().
  std::string temporaryFor(const std::string& out);
  /// Runs `write`, which writes to temporaries from temporaryFor: a FileError naming one (or a
  /// file in one, or a writer's own temporary beside it) is rethrown naming its output, the name
  /// the user gave, with the same reason and place.
  void namingOutputs(const std::function<void()>& write) const;
  /// Renames every temporary over its output; throws FileError naming an output it cannot move.
  void commit();

 private:
  std::vector<std::pair<std::string, std::string>> pending_;
};

}  // namespace rangemap::app
