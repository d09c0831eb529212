#include "common/units.h"

#include <algorithm>
#include <cstdio>

namespace dupin {

namespace {
std::string threeDigits(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}
} // namespace

const std::vector<std::string>& lengthUnits() {
  static const std::vector<std::string> units = {"m", "cm", "mm", "km", "ft", "in"};
  return units;
}

bool isLengthUnit(const std::string& units) {
  const auto& all = lengthUnits();
  return std::find(all.begin(), all.end(), units) != all.end();
}

std::string formatLength(double length, const std::string& units) {
  return units.empty() ? threeDigits(length) : threeDigits(length) + " " + units;
}

std::string formatVolume(double volume, const std::string& units) {
  return units.empty() ? threeDigits(volume) + " (cubic model units)" : threeDigits(volume) + " " + units + "^3";
}

} // namespace dupin
