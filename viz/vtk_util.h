#pragma once
/// Small helpers shared by the VTK writers (VTK types stay inside viz/).
#include <vtkSmartPointer.h>

#include <string>

class vtkUnstructuredGrid;

namespace dupin {

/// Writes an unstructured grid as binary appended .vtu (zlib) under a temporary name, then renames.
/// Throws OutputError.
void writeVtuAtomically(const std::string& path, vtkUnstructuredGrid* grid);

} // namespace dupin
