#pragma once
/// Numbers and words in messages, tables and file names: one formatter for the whole program.
#include <string>
#include <string_view>

namespace dupin {

/// Three significant digits, "%.3g": 0.3, 1.49e+10, 2.4e-05.
std::string formatShort(double x);

/// ASCII lower case (file extensions, keywords); other bytes unchanged.
std::string lowerCase(std::string_view s);

} // namespace dupin
