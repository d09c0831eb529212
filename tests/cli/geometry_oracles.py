"""Small vector helpers and geometric oracles shared by the end-to-end tests (independent of
dupin's own code)."""
import math


def sub(a, b):
    return [x - y for x, y in zip(a, b)]


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def norm(a):
    return math.sqrt(dot(a, a))


def circle_distance(a, b, c, d):
    """Distance of d from the circle through a, b, c (the line if they are collinear)."""
    u, v = sub(b, a), sub(c, a)
    w = cross(u, v)
    w2 = dot(w, w)
    span2 = max(dot(u, u), dot(v, v))
    if w2 <= 1e-18 * span2 * span2:  # collinear: the straight line is the limit of a circle
        e = u if dot(u, u) >= dot(v, v) else v
        q = sub(d, a)
        t = dot(q, e) / dot(e, e)
        return norm([q[k] - t * e[k] for k in range(3)])
    t = cross([dot(u, u) * vv - dot(v, v) * uu for uu, vv in zip(u, v)], w)
    centre = [a[k] + t[k] / (2 * w2) for k in range(3)]
    r = norm(sub(a, centre))
    n = [x / math.sqrt(w2) for x in w]
    q = sub(d, centre)
    h = dot(q, n)
    return math.hypot(h, norm([q[k] - h * n[k] for k in range(3)]) - r)


def bernstein(t):
    """Quadratic Bernstein polynomials at t."""
    return [(1 - t) ** 2, 2 * t * (1 - t), t * t]


def patch_point(patch, u, v):
    """The rational biquadratic Bezier patch of a cas.json `patches` entry at (u, v), evaluated here
    from its control points and weights (not by dupin or VTK)."""
    bu, bv = bernstein(u), bernstein(v)
    num, den = [0.0, 0.0, 0.0], 0.0
    for i in range(3):
        for j in range(3):
            w = patch["weights"][i][j] * bu[i] * bv[j]
            den += w
            for k in range(3):
                num[k] += w * patch["control_points"][i][j][k]
    return [x / den for x in num]


def vtk_bezier_hex_grid(cells):
    """A vtkUnstructuredGrid of rational VTK_BEZIER_HEXAHEDRON cells (degree 2) from volume.json
    `cells` entries (27 `control_points` and `weights` each, in VTK order), for VTK's own evaluation."""
    import vtk

    grid = vtk.vtkUnstructuredGrid()
    points = vtk.vtkPoints()
    points.SetDataTypeToDouble()
    weights = vtk.vtkDoubleArray()
    weights.SetName("RationalWeights")
    degrees = vtk.vtkIntArray()
    degrees.SetNumberOfComponents(3)
    degrees.SetName("HigherOrderDegrees")
    for c in cells:
        ids = []
        for x, w in zip(c["control_points"], c["weights"]):
            ids.append(points.InsertNextPoint(x))
            weights.InsertNextValue(w)
        grid.InsertNextCell(79, 27, ids)  # VTK_BEZIER_HEXAHEDRON
        degrees.InsertNextTuple3(2, 2, 2)
    grid.SetPoints(points)
    grid.GetPointData().SetRationalWeights(weights)
    grid.GetCellData().SetHigherOrderDegrees(degrees)
    return grid


def vtk_cell_jacobians(cells, n=3, h=1e-6):
    """Signed Jacobians det(f_u, f_v, f_s) of the cells of a volume.json (`cells` entries with
    27 `control_points` and `weights` in VTK order), evaluated by VTK's own rational Bézier
    hexahedron (python3-vtk9) on the (n+1)^3 grid of parameters, by central differences (one-sided
    at the faces). Returns one list of n+1 cubed values per cell."""
    import vtk

    grid = vtk_bezier_hex_grid(cells)
    out = []
    for cid in range(len(cells)):
        cell = grid.GetCell(cid)

        def at(p):
            x = [0.0, 0.0, 0.0]
            cell.EvaluateLocation(vtk.reference(0), p, x, [0.0] * 27)
            return x

        def partial(p, axis):
            lo, hi = list(p), list(p)
            lo[axis] = max(0.0, p[axis] - h)
            hi[axis] = min(1.0, p[axis] + h)
            a, b = at(lo), at(hi)
            return [(y - x) / (hi[axis] - lo[axis]) for x, y in zip(a, b)]

        dets = []
        for i in range(n + 1):
            for j in range(n + 1):
                for k in range(n + 1):
                    p = [i / n, j / n, k / n]
                    dets.append(dot(partial(p, 0), cross(partial(p, 1), partial(p, 2))))
        out.append(dets)
    return out


def bbox_diagonal(points):
    """Length of the bounding-box diagonal of 3D points."""
    return math.dist([min(p[i] for p in points) for i in range(3)], [max(p[i] for p in points) for i in range(3)])
