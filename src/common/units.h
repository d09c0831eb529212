#pragma once
/// Length units of a model (the design key "units", `--units`): dupin computes in the units of the
/// input coordinates and only prints them; the units make printed lengths and volumes readable and
/// let dupin warn when a thickness does not fit the size of the model (docs/design-json.md).
#include <string>
#include <vector>

namespace dupin {

/// The accepted unit names: m, cm, mm, km, ft, in.
const std::vector<std::string>& lengthUnits();

/// True if `units` is one of lengthUnits().
bool isLengthUnit(const std::string& units);

/// "0.3 m"; without units (empty string) just "0.3". Three significant digits.
std::string formatLength(double length, const std::string& units);

/// "14.9 m^3"; without units "14.9 (cubic model units)".
std::string formatVolume(double volume, const std::string& units);

} // namespace dupin
