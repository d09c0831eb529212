#pragma once
/// Numbers in messages and tables: one formatter for the whole program.
#include <string>

namespace dupin {

/// Three significant digits, "%.3g": 0.3, 1.49e+10, 2.4e-05.
std::string formatShort(double x);

} // namespace dupin
