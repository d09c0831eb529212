#pragma once
/// Small helpers shared by the VTK writers (VTK types stay inside viz/).
#include "geometry/circular_arc.h"
#include "geometry/cyclide_patch.h"

#include <vtkDoubleArray.h>
#include <vtkIntArray.h>
#include <vtkSmartPointer.h>

#include <string>
#include <vector>

class vtkUnstructuredGrid;
class vtkPolyData;

namespace dupin {

class CyclidicCell;
struct VolumeStructure;

/// Writes an unstructured grid as binary appended .vtu (zlib) under a temporary name, then renames.
/// Throws OutputError.
void writeVtuAtomically(const std::string& path, vtkUnstructuredGrid* grid);

/// The same for polygon data as binary appended .vtp (zlib). Throws OutputError.
void writeVtpAtomically(const std::string& path, vtkPolyData* poly);

/// An empty named array with `components` components per tuple.
vtkSmartPointer<vtkDoubleArray> namedDoubleArray(const char* name, int components = 1);
vtkSmartPointer<vtkIntArray> namedIntArray(const char* name);

/// One VTK_BEZIER_QUADRILATERAL (degree 2, rational weights set through SetRationalWeights and
/// SetHigherOrderDegrees) per patch, in the order given, each with its own 9 points (double
/// precision, vtkHigherOrderQuadrilateral::PointIndexFromIJK order). No other arrays.
/// Throws ComputationError if a control point is at infinity (weight 0: VTK stores Cartesian points).
vtkSmartPointer<vtkUnstructuredGrid> bezierPatchGrid(const std::vector<CyclidePatch>& patches);

/// Every arc as rational degree-2 VTK_BEZIER_CURVE cells (points [P0, P2, P1], weights 1, 1, w;
/// arcs over 120 degrees are split). `owner` (optional) receives, per VTK cell, the index of its arc.
vtkSmartPointer<vtkUnstructuredGrid> bezierArcGrid(const std::vector<CircularArc>& arcs, std::vector<int>* owner);

/// One VTK_BEZIER_HEXAHEDRON (degree 2, rational) per cell with its own 27 points placed with
/// vtkHigherOrderHexahedron::PointIndexFromIJK. Throws ComputationError for a control point at infinity.
vtkSmartPointer<vtkUnstructuredGrid> bezierHexGrid(const std::vector<const CyclidicCell*>& cells);

/// Adds the per-cell arrays of a 3D structure to `grid`, whose cell i comes from exact cell
/// `parent[i]`: layer (1 .. L: layer 1 rests on the CAS; exact cell c is in layer c / F + 1),
/// face, volume, orthogonality_error, circularity_error, thickness, iso_curve_circularity,
/// umbilic (from volume.cellMetrics, which must be computed); "layer" active.
void addVolumeCellData(vtkUnstructuredGrid* grid, const VolumeStructure& volume, const std::vector<int>& parent);

} // namespace dupin
