#include <rangemap/observation/LazyLoadPath.h>

#include <cctype>
#include <mutex>

namespace rangemap {
namespace {

std::mutex& baseMutex() {
  static std::mutex m;
  return m;
}

std::string& baseValue() {
  static std::string base = ".";
  return base;
}

bool isAbsolute(const std::string& f) {
  if (!f.empty() && (f[0] == '/' || f[0] == '\\')) return true;
  return f.size() >= 3 && std::isalpha(static_cast<unsigned char>(f[0])) && f[1] == ':' &&
         (f[2] == '\\' || f[2] == '/');
}

}  // namespace

std::string getLazyLoadPathBase() {
  std::lock_guard lock(baseMutex());
  return baseValue();
}

void setLazyLoadPathBase(const std::string& path) {
  std::lock_guard lock(baseMutex());
  baseValue() = path;
}

std::string resolveLazyLoadPath(const std::string& base, const std::string& file) {
  if (isAbsolute(file)) return file;
  if (base.empty()) return file;
  if (base.back() == '/' || base.back() == '\\') return base + file;
  return base + "/" + file;
}

}  // namespace rangemap
