#include "viz/image_strip.h"

#include "common/atomic_file.h"
#include "common/error.h"

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPNGWriter.h>
#include <vtkSmartPointer.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace dupin {

void writeImageStrip(const std::string& path, const std::vector<std::string>& panels, int gap) {
  if (panels.empty()) throw std::invalid_argument("writeImageStrip: no panels");
  std::vector<vtkSmartPointer<vtkImageData>> images;
  int width = 0, height = 0;
  for (const std::string& panel : panels) {
    vtkNew<vtkPNGReader> reader;
    if (!reader->CanReadFile(panel.c_str())) throw InputError(panel, "not a readable PNG file");
    reader->SetFileName(panel.c_str());
    reader->Update();
    auto image = vtkSmartPointer<vtkImageData>::New();
    image->ShallowCopy(reader->GetOutput());
    int dims[3];
    image->GetDimensions(dims);
    const int channels = image->GetNumberOfScalarComponents();
    if (dims[0] < 1 || dims[1] < 1 || channels < 3 || image->GetScalarType() != VTK_UNSIGNED_CHAR)
      throw InputError(panel, "not an 8-bit RGB picture");
    width += dims[0] + (images.empty() ? 0 : gap);
    height = std::max(height, dims[1]);
    images.push_back(image);
  }
  vtkNew<vtkImageData> strip;
  strip->SetDimensions(width, height, 1);
  strip->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* out = static_cast<unsigned char*>(strip->GetScalarPointer());
  std::fill(out, out + 3 * static_cast<size_t>(width) * height, static_cast<unsigned char>(255));
  int x0 = 0;
  for (const auto& image : images) {
    int dims[3];
    image->GetDimensions(dims);
    const int channels = image->GetNumberOfScalarComponents();
    const auto* in = static_cast<const unsigned char*>(image->GetScalarPointer());
    // VTK images run bottom-up: align the tops by offsetting the rows of shorter panels.
    const int y0 = height - dims[1];
    for (int y = 0; y < dims[1]; ++y)
      for (int x = 0; x < dims[0]; ++x)
        for (int c = 0; c < 3; ++c)
          out[3 * (static_cast<size_t>(y + y0) * width + x0 + x) + c] =
              in[channels * (static_cast<size_t>(y) * dims[0] + x) + c];
    x0 += dims[0] + gap;
  }
  const std::string tmp = temporaryPathFor(path);
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(tmp.c_str());
  writer->SetInputData(strip);
  writer->Write();
  if (writer->GetErrorCode() != 0) {
    std::remove(tmp.c_str());
    throw OutputError(path, "could not write the picture strip");
  }
  commitTemporary(tmp, path);
}

} // namespace dupin
