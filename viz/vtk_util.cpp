#include "viz/vtk_util.h"

#include "common/atomic_file.h"
#include "common/error.h"

#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <cstdio>

namespace dupin {

void writeVtuAtomically(const std::string& path, vtkUnstructuredGrid* grid) {
  const std::string tmp = temporaryPathFor(path);
  auto writer = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
  writer->SetFileName(tmp.c_str());
  writer->SetInputData(grid);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1) {
    std::remove(tmp.c_str());
    throw OutputError(path, "VTK could not write the file");
  }
  commitTemporary(tmp, path);
}

} // namespace dupin
