#pragma once
/// Offscreen pictures of dupin's structures (VTK, OpenGL through X11: run under `xvfb-run -a`
/// where there is no display). The scene functions turn a structure into what is drawn; one
/// function renders a scene to a PNG file.
#include "cas/cyclidic_cas.h"
#include "mesh/polygon_mesh.h"
#include "volume/volume_structure.h"

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace dupin {

/// What to draw: surfaces (exact patches, tessellated when rendered to the picture's pixel size;
/// or polygons read from a file), arcs (drawn as tubes) and nodes (small spheres), a title, and a
/// preferred view. Built by the scene functions below; the geometry is held inside viz/ (opaque
/// here).
class RenderScene {
public:
  struct Data;
  RenderScene();
  explicit RenderScene(std::shared_ptr<const Data> data);

  /// First title line (e.g. the file name) and further lines of key figures.
  const std::string& title() const;
  const std::vector<std::string>& notes() const;
  /// Names of the cell arrays the surfaces can be coloured by (RenderOptions::metric), and the default.
  const std::vector<std::string>& metrics() const;
  const std::string& defaultMetric() const;
  /// Axis-aligned bounds (xmin, xmax, ymin, ymax, zmin, zmax) of everything drawn.
  std::array<double, 6> bounds() const;
  /// Numbers of drawn surfaces (exact patches plus polygons from files), arcs (exact arcs plus
  /// polyline pieces from files) and nodes.
  int numSurfaceCells() const;
  int numArcs() const;
  int numNodes() const;

  const Data& data() const { return *data_; }

private:
  std::shared_ptr<const Data> data_;
};

struct RenderOptions {
  int width = 1600, height = 1200; ///< pixels
  /// Cell array to colour the surfaces by (one of RenderScene::metrics()); empty = the scene's default.
  std::string metric;
  bool showTitle = true;
  bool showScalarBar = true;
  /// Tube radius of the arcs and node sphere radius, relative to the bounding-box diagonal
  /// (0 = automatic: 0.0015 and 0.004, but at most 1/6 of the shortest arc).
  double tubeRadius = 0.0, nodeRadius = 0.0;
  std::array<double, 3> background{0.97, 0.97, 0.95}; ///< RGB in [0, 1]
};

/// How a 3D structure is cut open so that its layers show. The cells whose centres lie in a
/// wedge around the structure's mean normal (the average of the CAS normals; "up") are removed;
/// the wedge opens toward the camera and widens with the layer (the top layer loses most), so
/// every layer and the CAS appear as steps.
struct CutAway {
  bool enabled = true;
  double azimuthDeg = -60.0;  ///< direction of the wedge and of the camera, around "up"
  double baseAngleDeg = 40.0; ///< full opening of the wedge at the lowest cell layer
  double stepAngleDeg = 25.0; ///< added per layer above
};

/// Surfaces: the exact patches (cell data face, circularity, umbilic, area; default "area");
/// arcs; nodes. Title: `name`, vertices/faces, max face circularity. The patches and arcs are
/// kept exact; renderToPng tessellates them to the picture's pixel size.
RenderScene casScene(const CyclidicCas& cas, const std::string& name);

/// Surfaces: the faces of the exact cells outside the cut-away that can be seen (a face shared by
/// two kept cells lies inside and is left out); cell data layer (1 .. L, layer 1 on the CAS),
/// face, volume, orthogonality_error, circularity_error, thickness, iso_curve_circularity,
/// umbilic (default "layer"); the arcs bounding the drawn faces and their nodes. Exact, as for
/// casScene. Requires computeVolumeMetrics() (std::invalid_argument).
RenderScene volumeScene(const VolumeStructure& volume, const std::string& name, const CutAway& cut = {});

/// A polygon mesh (e.g. what `dupin network` or `dupin circularize` writes): its faces shaded
/// flat with their edges drawn, cell data face, sides (vertices of the face) and, when every face
/// is a quad, circularity (concyclicity residual relative to the diagonal); drawn in one colour
/// unless a metric is asked for. `path` names the file (the title shows its file name). Throws
/// InputError(path) for a mesh without faces, a non-finite vertex or a face index out of range.
RenderScene meshScene(const PolygonMesh& mesh, const std::string& path);

/// Whatever a .vtu (or .vtm) file holds: 2D/3D cells as surfaces (Bezier cells subdivided), 1D
/// cells as tubes, vertices as spheres; colourable by any of its 1-component cell arrays.
/// Throws InputError if the file cannot be read.
RenderScene fileScene(const std::string& path, int subdivisionLevel = 3);

/// The same scene with another title and notes (e.g. one panel of a picture strip).
RenderScene retitled(const RenderScene& scene, const std::string& title, const std::vector<std::string>& notes);

/// Renders `scene` offscreen and writes a PNG (atomically: temporary file, then rename).
/// Camera: a 3/4 view from the scene's preferred direction fitting the bounds. Needs an X display
/// (Debian's VTK renders through GLX and aborts the process without one): throws ComputationError
/// asking to run under `xvfb-run -a` if DISPLAY is unset or cannot be opened. InputError if
/// `options.metric` is not one of the scene's metrics or the size is not positive; OutputError if
/// the file cannot be written.
void renderToPng(const std::string& pngPath, const RenderScene& scene, const RenderOptions& options = {});

/// True if an X display can be opened (DISPLAY set and reachable). Opens and closes a connection,
/// which resets an X server that has no other client (harmless, but renderToPng does not need this).
bool displayAvailable();

} // namespace dupin
