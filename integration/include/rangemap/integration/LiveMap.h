#pragma once

#include <rangemap/integration/DepthImageInsertion.h>
#include <rangemap/integration/MetricMap.h>
#include <rangemap/integration/ReadWriteLock.h>

#include <concepts>
#include <cstdint>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <type_traits>
#include <utility>

namespace rangemap {

/// A map that makes cheap copy-on-write copies of itself (VoxelMap::snapshot).
template <class M>
concept SnapshotMap = std::movable<M> && requires(M& map) {
  { map.snapshot() } -> std::same_as<M>;
};

namespace detail {

/// LiveMap's storage for maps that make snapshots: the writer works on a map of its own and,
/// after each update, publishes a snapshot of it. A reader takes the newest snapshot and keeps it
/// as long as it likes. The mutex guards only the copy of one shared pointer (an increment), so
/// a reader never waits for an insertion. (Not std::atomic<std::shared_ptr>: libstdc++ 12's
/// hides its lock from ThreadSanitizer, which then reports races that are not there.)
template <class Map>
class PublishedSnapshots {
 public:
  class View {
   public:
    const Map& operator*() const { return version_->map; }
    const Map* operator->() const { return &version_->map; }
    /// The updates (scans) this view's map has taken since the LiveMap was made.
    std::uint64_t updates() const { return version_->updates; }

   private:
    friend PublishedSnapshots;
    struct Version {
      Map map;
      std::uint64_t updates;
    };
    explicit View(std::shared_ptr<const Version> version) : version_(std::move(version)) {}
    std::shared_ptr<const Version> version_;
  };

  template <class... Args>
  explicit PublishedSnapshots(Args&&... args) : writer_(std::forward<Args>(args)...) {
    publish();
  }

  View read() const {
    const std::lock_guard<std::mutex> lock(published_mutex_);
    return View(published_);
  }

  template <class F>
  decltype(auto) write(F&& update) {
    ++updates_;
    using Result = decltype(std::forward<F>(update)(writer_));
    if constexpr (std::is_void_v<Result>) {
      std::forward<F>(update)(writer_);
      publish();
    } else {
      Result result = std::forward<F>(update)(writer_);
      publish();
      return result;
    }
  }

  const Map& writerMap() const { return writer_; }

 private:
  void publish() {
    std::shared_ptr<const typename View::Version> newest =
        std::make_shared<const typename View::Version>(typename View::Version{writer_.snapshot(), updates_});
    const std::lock_guard<std::mutex> lock(published_mutex_);
    published_.swap(newest);  // the previous version is freed (if no view holds it) after unlocking
  }

  Map writer_;
  std::uint64_t updates_ = 0;
  mutable std::mutex published_mutex_;
  std::shared_ptr<const typename View::Version> published_;
};

/// LiveMap's storage for the other maps (the octrees, which cannot be copied cheaply): one map
/// behind a writer-preferring read-write lock. A view holds the lock shared, so a reader waits at
/// most for the update in progress (or the one waiting to start), and the writer waits for the
/// views open when it asked.
template <class Map>
class LockedMap {
 public:
  class View {
   public:
    const Map& operator*() const { return owner_->map_; }
    const Map* operator->() const { return &owner_->map_; }
    std::uint64_t updates() const { return owner_->updates_; }

   private:
    friend LockedMap;
    explicit View(const LockedMap& owner) : owner_(&owner), lock_(owner.lock_) {}
    const LockedMap* owner_;
    std::shared_lock<ReadWriteLock> lock_;
  };

  template <class... Args>
  explicit LockedMap(Args&&... args) : map_(std::forward<Args>(args)...) {}

  View read() const { return View(*this); }

  template <class F>
  decltype(auto) write(F&& update) {
    const std::unique_lock<ReadWriteLock> lock(lock_);
    ++updates_;
    return std::forward<F>(update)(map_);
  }

  const Map& writerMap() const { return map_; }

 private:
  Map map_;
  std::uint64_t updates_ = 0;  // changed under the exclusive lock, read under the shared one
  mutable ReadWriteLock lock_;
};

}  // namespace detail

/// A map that one thread builds while any number of threads query it: each query sees the map
/// as it was between two whole updates (scans), never half of one.
///
/// - VoxelMap (any SnapshotMap): views are snapshots. read() never waits for an insertion; a view
///   stays the same however long it is kept, and costs the blocks that later scans copy.
/// - The octrees: views hold a writer-preferring read lock. read() waits at most for the scan
///   being inserted (or about to be); a view kept open delays the next scan, so keep views
///   short.
///
/// LiveMap is itself a MetricMap: insertObservationInto(live, ...) and insertObservations(live,
/// ...) insert through it and publish after every scan. Every writing call (insertScan,
/// insertDepthImage, update) must come from one thread at a time; read() from any thread.
template <MetricMap Map>
class LiveMap {
  using Storage = std::conditional_t<SnapshotMap<Map>, detail::PublishedSnapshots<Map>, detail::LockedMap<Map>>;

 public:
  /// What read() gives: `*view` and `view->` are the map as of view.updates() updates.
  using View = typename Storage::View;

  /// Constructs the map in place from the arguments of one of its constructors.
  template <class... Args>
  explicit LiveMap(Args&&... args) : storage_(std::forward<Args>(args)...) {}

  /// The map as it is between two updates, to query from any thread.
  View read() const { return storage_.read(); }

  /// Runs update(map) as one update: readers see the map before it or after it, nothing between.
  /// Its result is returned. An update that throws leaves the map as far as it got: the octrees'
  /// readers see that at once, a snapshot map's with the next update.
  template <class F>
  decltype(auto) update(F&& update) {
    return storage_.write(std::forward<F>(update));
  }

  bool insertScan(const Scan& scan, InsertStats* stats = nullptr) {
    return update([&](Map& map) { return map.insertScan(scan, stats); });
  }

  bool insertDepthImage(const DepthImageView& image, InsertStats* stats = nullptr)
    requires DepthImageMap<Map>
  {
    return update([&](Map& map) { return map.insertDepthImage(image, stats); });
  }

  // What insertion asks of a map before it builds a scan: fixed when the map is made.
  bool wantsDepthImages() const
    requires DepthImageMap<Map>
  {
    return storage_.writerMap().wantsDepthImages();
  }
  ScanFields scanFields() const { return scanFieldsOf(storage_.writerMap()); }
  std::optional<EndVoxelGrid> endVoxelGrid() const { return endVoxelGridOf(storage_.writerMap()); }
  Eigen::Vector3d mapOrigin() const { return storage_.writerMap().mapOrigin(); }

 private:
  Storage storage_;
};

}  // namespace rangemap
