#pragma once
/// A PNG plot of the singular-value spectrum of a degree-of-freedom experiment (`dupin dof --plot`),
/// drawn into an image without a display (no X needed).
#include "volume/dof.h"

#include <string>

namespace dupin {

/// Writes `pngPath` (atomically): log10(sigma_k / sigma_max) over the index k of the computed
/// singular values of `result` (all of them from the dense SVD, the kernel and the values just above
/// it from the sparse path; values below 1e-16 sigma_max are drawn at -16), blue above the rank
/// threshold, red at or below it, the threshold as an orange horizontal line and the gap (between k =
/// rank and rank + 1) as a green vertical line; a title with the experiment, rank, d.o.f. and gap.
/// Throws OutputError if the file cannot be written.
void writeSpectrumPlot(const std::string& pngPath, const DofResult& result, int width = 900, int height = 540);

} // namespace dupin
