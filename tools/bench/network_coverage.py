#!/usr/bin/python3
"""Independent coverage of a quad network over a surface (docs/benchmarks.md, issue 14): sample the
surface's triangles uniformly by area (seeded), count a sample as covered if the closest point of the
quads (each as two triangles, vtkCellLocator) is nearer than tau x the median network edge.
Usage: /usr/bin/python3 network_coverage.py SURFACE NETWORK [tau [samples]]"""
import sys, math, random
import vtk

def read(path):
    if path.endswith('.obj'):
        r = vtk.vtkOBJReader()
    elif path.endswith('.off'):
        # OFF reader by hand
        t = open(path).read().split()
        nv, nf = int(t[1]), int(t[2]); i = 4
        pts = vtk.vtkPoints(); polys = vtk.vtkCellArray()
        for k in range(nv):
            pts.InsertNextPoint(float(t[i]), float(t[i+1]), float(t[i+2])); i += 3
        for k in range(nf):
            n = int(t[i]); ids = [int(x) for x in t[i+1:i+1+n]]; i += 1 + n
            polys.InsertNextCell(n, ids)
        pd = vtk.vtkPolyData(); pd.SetPoints(pts); pd.SetPolys(polys); return pd
    else:
        r = vtk.vtkPLYReader()
    r.SetFileName(path); r.Update(); return r.GetOutput()

def coverage(surface_path, network_path, tau=0.05, samples_per_unit=None, n=200000):
    s = read(surface_path); q = read(network_path)
    tf = vtk.vtkTriangleFilter(); tf.SetInputData(s); tf.Update(); s = tf.GetOutput()
    tq = vtk.vtkTriangleFilter(); tq.SetInputData(q); tq.Update(); qt = tq.GetOutput()
    # median network edge
    edges = []
    for c in range(q.GetNumberOfCells()):
        cell = q.GetCell(c); m = cell.GetNumberOfPoints()
        for k in range(m):
            a = q.GetPoint(cell.GetPointId(k)); b = q.GetPoint(cell.GetPointId((k + 1) % m))
            edges.append(math.dist(a, b))
    edges.sort(); h = edges[len(edges) // 2]
    loc = vtk.vtkCellLocator(); loc.SetDataSet(qt); loc.BuildLocator()
    areas = []
    for c in range(s.GetNumberOfCells()):
        ids = s.GetCell(c).GetPointIds()
        a, b, cc = (s.GetPoint(ids.GetId(k)) for k in range(3))
        u = [b[i] - a[i] for i in range(3)]; v = [cc[i] - a[i] for i in range(3)]
        w = [u[1]*v[2]-u[2]*v[1], u[2]*v[0]-u[0]*v[2], u[0]*v[1]-u[1]*v[0]]
        areas.append((0.5 * math.sqrt(sum(x*x for x in w)), a, b, cc))
    total = sum(x[0] for x in areas)
    rng = random.Random(1)
    covered = 0.0
    closest = [0.0]*3; cid = vtk.reference(0); sid = vtk.reference(0); d2 = vtk.reference(0.0)
    for area, a, b, cc in areas:
        k = max(1, int(round(n * area / total)))
        hit = 0
        for _ in range(k):
            r1, r2 = rng.random(), rng.random()
            if r1 + r2 > 1: r1, r2 = 1 - r1, 1 - r2
            p = [a[i] + r1 * (b[i] - a[i]) + r2 * (cc[i] - a[i]) for i in range(3)]
            loc.FindClosestPoint(p, closest, cid, sid, d2)
            hit += math.sqrt(d2.get()) < tau * h
        covered += area * hit / k
    return covered / total, h

if __name__ == '__main__':
    tau = float(sys.argv[3]) if len(sys.argv) > 3 else 0.05
    f, h = coverage(sys.argv[1], sys.argv[2], tau, n=int(sys.argv[4]) if len(sys.argv) > 4 else 100000)
    print(f"independent coverage {100*f:.2f} % (tau {tau} x median edge {h:.4g})")
