#include "viz/spectrum_plot.h"

#include "common/atomic_file.h"
#include "common/error.h"

#include <vtkFreeTypeTools.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkStdString.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

namespace dupin {

namespace {

using Rgb = std::array<unsigned char, 3>;

/// An RGB canvas with (0, 0) at the bottom left (VTK's image order).
class Canvas {
public:
  Canvas(int width, int height) : width_(width), height_(height) {
    image_->SetDimensions(width, height, 1);
    image_->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
    std::fill_n(static_cast<unsigned char*>(image_->GetScalarPointer()), 3 * width * height, 255);
  }
  void set(int x, int y, const Rgb& c) {
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
    auto* p = static_cast<unsigned char*>(image_->GetScalarPointer(x, y, 0));
    std::copy(c.begin(), c.end(), p);
  }
  void fill(int x0, int y0, int x1, int y1, const Rgb& c) {
    for (int y = std::min(y0, y1); y <= std::max(y0, y1); ++y)
      for (int x = std::min(x0, x1); x <= std::max(x0, x1); ++x) set(x, y, c);
  }
  /// Text with its bottom left corner at (x, y), dark grey, blended by the glyphs' alpha.
  void text(const std::string& s, int x, int y, int size) {
    vtkNew<vtkTextProperty> property;
    property->SetFontSize(size);
    property->SetColor(0.15, 0.15, 0.15);
    property->SetJustificationToLeft();
    property->SetVerticalJustificationToBottom();
    vtkNew<vtkImageData> glyphs;
    int dims[2] = {0, 0};
    if (!vtkFreeTypeTools::GetInstance()->RenderString(property.GetPointer(), vtkStdString(s), 72, glyphs.GetPointer(),
                                                       dims))
      return;
    int extent[6];
    glyphs->GetExtent(extent);
    if (glyphs->GetNumberOfScalarComponents() != 4) return;
    for (int j = extent[2]; j <= extent[3]; ++j)
      for (int i = extent[0]; i <= extent[1]; ++i) {
        const auto* g = static_cast<unsigned char*>(glyphs->GetScalarPointer(i, j, 0));
        const double a = g[3] / 255.0;
        const int px = x + i - extent[0], py = y + j - extent[2];
        if (a <= 0.0 || px < 0 || py < 0 || px >= width_ || py >= height_) continue;
        auto* p = static_cast<unsigned char*>(image_->GetScalarPointer(px, py, 0));
        for (int c = 0; c < 3; ++c) p[c] = static_cast<unsigned char>(std::lround((1 - a) * p[c] + a * g[c]));
      }
  }
  vtkImageData* image() { return image_; }

private:
  int width_, height_;
  vtkNew<vtkImageData> image_;
};

std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

} // namespace

void writeSpectrumPlot(const std::string& pngPath, const DofResult& r, int width, int height) {
  const Rgb grid{225, 225, 225}, axis{90, 90, 90}, above{31, 92, 190}, zero{205, 40, 40}, thresholdColour{240, 150, 20},
      gapColour{30, 160, 60};
  Canvas canvas(width, height);
  const int left = 70, right = width - 20, bottom = 50, top = height - 50;
  const int count = static_cast<int>(r.singularValues.size());
  const int kMin = r.first + 1, kMax = std::max(kMin + 1, r.first + count);
  const double yMin = -16.0, yMax = 0.5;
  auto px = [&](double k) { return left + static_cast<int>(std::lround((k - kMin) / (kMax - kMin) * (right - left))); };
  auto py = [&](double y) {
    return bottom + static_cast<int>(std::lround((y - yMin) / (yMax - yMin) * (top - bottom)));
  };
  // Decades of sigma / sigma_max.
  for (int d = -16; d <= 0; d += 2) {
    canvas.fill(left, py(d), right, py(d), grid);
    canvas.text("1e" + std::to_string(d), 8, py(d) - 6, 13);
  }
  canvas.fill(left, bottom, right, bottom, axis);
  canvas.fill(left, bottom, left, top, axis);
  canvas.text(std::to_string(kMin), left, bottom - 22, 13);
  canvas.text(std::to_string(kMax), right - 8 * static_cast<int>(std::to_string(kMax).size()), bottom - 22, 13);
  canvas.text("k (index of sigma_k, descending)", (left + right) / 2 - 110, bottom - 40, 13);
  // The threshold (dashed) and the gap.
  const double thresholdY = std::log10(r.threshold);
  for (int x = left; x <= right; x += 12)
    canvas.fill(x, py(thresholdY), std::min(right, x + 6), py(thresholdY) + 1, thresholdColour);
  // Markers narrower than half the spacing of k, so that they stay on their side of the gap line.
  const int dot = std::clamp((right - left) / std::max(1, 2 * (kMax - kMin)) - 1, 1, 4);
  for (int i = 0; i < count; ++i) {
    const double s = r.sigmaMax > 0.0 ? r.singularValues[i] / r.sigmaMax : 0.0;
    const double y = std::max(yMin, std::log10(std::max(s, 1e-300)));
    const int x = px(kMin + i), yy = py(y);
    canvas.fill(x - dot, yy - dot, x + dot, yy + dot, s > r.threshold ? above : zero);
  }
  if (r.rank >= kMin && r.rank < kMax) { // over the markers, so that it stays visible
    const int x = (px(r.rank) + px(r.rank + 1)) / 2;
    canvas.fill(x, bottom, x + 1, top, gapColour);
  }
  canvas.text(r.what + ": rank " + std::to_string(r.rank) + ", dof " + std::to_string(r.dof) + " of " +
                  std::to_string(r.unknowns) + " unknowns, gap " + sci(r.gap) + " (" + r.method + ")",
              left, height - 30, 15);
  canvas.text("log10 sigma_k / sigma_max; threshold " + sci(r.threshold), left, height - 48, 12);

  const std::string tmp = temporaryPathFor(pngPath);
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(tmp.c_str());
  writer->SetInputData(canvas.image());
  writer->Write();
  if (writer->GetErrorCode() != 0) {
    std::remove(tmp.c_str());
    throw OutputError(pngPath, "could not write the plot");
  }
  commitTemporary(tmp, pngPath);
}

} // namespace dupin
