#include "common/format.h"

#include <cstdio>

namespace dupin {

std::string formatShort(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

} // namespace dupin
