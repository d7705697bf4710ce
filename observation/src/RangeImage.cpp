#include <rangemap/observation/RangeImage.h>

#include <charconv>
#include <cstdlib>
#include <string>

namespace rangemap {

double decimalRangeUnits(float range_units) {
  char text[32];
  const auto [end, ec] = std::to_chars(text, text + sizeof text, range_units);
  return ec == std::errc() ? std::strtod(std::string(text, end).c_str(), nullptr) : double(range_units);
}

}  // namespace rangemap
