#include <rangemap/integration/ReadWriteLock.h>

#include <cerrno>
#include <system_error>

namespace rangemap {

namespace {

void check(int error, const char* what) {
  if (error != 0) throw std::system_error(error, std::generic_category(), what);
}

}  // namespace

ReadWriteLock::ReadWriteLock() {
  pthread_rwlockattr_t attributes;
  check(pthread_rwlockattr_init(&attributes), "pthread_rwlockattr_init");
  check(pthread_rwlockattr_setkind_np(&attributes, PTHREAD_RWLOCK_PREFER_WRITER_NONRECURSIVE_NP),
        "pthread_rwlockattr_setkind_np");
  const int error = pthread_rwlock_init(&lock_, &attributes);
  pthread_rwlockattr_destroy(&attributes);
  check(error, "pthread_rwlock_init");
}

ReadWriteLock::~ReadWriteLock() { pthread_rwlock_destroy(&lock_); }

void ReadWriteLock::lock() { check(pthread_rwlock_wrlock(&lock_), "pthread_rwlock_wrlock"); }
void ReadWriteLock::unlock() { pthread_rwlock_unlock(&lock_); }
void ReadWriteLock::lock_shared() {
  // EAGAIN (too many readers) is the one error a correct caller can meet; retry until one leaves.
  int error;
  while ((error = pthread_rwlock_rdlock(&lock_)) == EAGAIN) {
  }
  check(error, "pthread_rwlock_rdlock");
}
void ReadWriteLock::unlock_shared() { pthread_rwlock_unlock(&lock_); }

}  // namespace rangemap
