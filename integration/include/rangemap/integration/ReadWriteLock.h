#pragma once

#include <pthread.h>

namespace rangemap {

/// A shared mutex (SharedLockable: works with std::unique_lock and std::shared_lock) that lets a
/// waiting writer in before readers that arrive after it. std::shared_mutex on glibc prefers
/// readers, so two threads querying in a loop can keep a map's insertion waiting for ever; here
/// a query waits at most for the insertion in progress or about to start. Not recursive: a
/// thread holding it shared must not take it shared again while a writer may be waiting.
class ReadWriteLock {
 public:
  ReadWriteLock();
  ~ReadWriteLock();
  ReadWriteLock(const ReadWriteLock&) = delete;
  ReadWriteLock& operator=(const ReadWriteLock&) = delete;

  void lock();
  void unlock();
  void lock_shared();
  void unlock_shared();

 private:
  pthread_rwlock_t lock_;
};

}  // namespace rangemap
