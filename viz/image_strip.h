#pragma once
/// Pictures side by side in one PNG (e.g. the steps of the soap-film sequence of `dupin fit
/// --mean-curvature START:STOP:STEP`).
#include <string>
#include <vector>

namespace dupin {

/// Reads the PNG files `panels` (RGB or RGBA, any sizes) and writes `path` (atomically) with them
/// side by side from left to right, top-aligned on a white background, `gap` pixels apart.
/// Throws InputError naming a panel that cannot be read, OutputError if `path` cannot be written,
/// std::invalid_argument for an empty list.
void writeImageStrip(const std::string& path, const std::vector<std::string>& panels, int gap = 8);

} // namespace dupin
