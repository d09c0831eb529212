#include "common/units.h"

#include "common/format.h"

#include <algorithm>

namespace dupin {

const std::vector<std::string>& lengthUnits() {
  static const std::vector<std::string> units = {"m", "cm", "mm", "km", "ft", "in"};
  return units;
}

bool isLengthUnit(const std::string& units) {
  const auto& all = lengthUnits();
  return std::find(all.begin(), all.end(), units) != all.end();
}

std::string formatLength(double length, const std::string& units) {
  return units.empty() ? formatShort(length) : formatShort(length) + " " + units;
}

std::string formatVolume(double volume, const std::string& units) {
  return units.empty() ? formatShort(volume) + " (cubic model units)" : formatShort(volume) + " " + units + "^3";
}

} // namespace dupin
