"""Where a run failed, read from its ParaView output (steps/*.vtm), not from
summary.json: so a test can check the failure classifier against evidence
it did not compute.

    ev = FailureEvidence(folder)   # the first and the last written state
    ev.eroded      FE sub-cells (Q_p cells are written as p^dim sub-cells)
                   present in the first state and gone in the last:
                   reference centres, (n, 2) [m]
    ev.broken      reference midpoints of the broken springs (n, 2) [m]
    ev.separated   reference midpoints of the intact springs whose particles
                   are now at least the kernel support 2h apart: such a pair
                   carries no force any more (n, 2) [m]
    ev.failed      all three together
    ev.piece_of(x, y)  the piece (connected part of the material) holding the
                   material point nearest to reference (x, y)

Pieces: FE sub-cells that share a node are joined, particles joined by an
intact spring shorter than 2h, and every slave particle of the overlap
joined to the FE sub-cell nearest to its reference position (it moves with
that element). Needs numpy and ParaView's VTK Python modules (Debian:
python3-numpy, python3-paraview); `available()` says whether they import.
"""
import os

try:
    import numpy as np
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader, vtkXMLUnstructuredGridReader
    _error = None
except ImportError as e:  # reported by available()
    _error = str(e)


def available():
    """None when numpy and vtkmodules import, else the import error."""
    return _error


def _read(path):
    r = vtkXMLUnstructuredGridReader() if path.endswith(".vtu") else vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


def _reference_points(ds):
    x = vtk_to_numpy(ds.GetPoints().GetData())
    u = vtk_to_numpy(ds.GetPointData().GetArray("displacement"))
    return (x - u)[:, :2]


def _cells(ds):
    n = ds.GetNumberOfCells()
    return vtk_to_numpy(ds.GetCells().GetConnectivityArray()).reshape(n, -1)


class _Pieces:
    def __init__(self, n):
        self.parent = list(range(n))

    def find(self, a):
        while self.parent[a] != a:
            self.parent[a] = self.parent[self.parent[a]]
            a = self.parent[a]
        return a

    def join(self, a, b):
        a, b = self.find(a), self.find(b)
        if a != b:
            self.parent[a] = b


class FailureEvidence:
    def __init__(self, folder, smoothing_length_factor=1.3):
        steps = os.path.join(folder, "steps")
        states = sorted(f[:-4] for f in os.listdir(steps) if f.endswith(".vtm"))
        first, last = (os.path.join(steps, states[i]) for i in (0, -1))
        self.time_steps = states
        fe0, fe1 = (os.path.join(d, "fem_0.vtu") for d in (first, last))
        sph1 = os.path.join(last, "sph.vtp")
        empty = np.zeros((0, 2))
        self.eroded, self.broken, self.separated = empty, empty, empty
        centres, nfe = empty, 0
        if os.path.exists(fe1):
            g0, g1 = _read(fe0), _read(fe1)
            c0 = _reference_points(g0)[_cells(g0)].mean(axis=1)
            c1 = _reference_points(g1)[_cells(g1)].mean(axis=1)
            key = lambda c: (round(c[0] * 1e8), round(c[1] * 1e8))
            kept = set(map(key, c1))
            self.eroded = np.array([c for c in c0 if key(c) not in kept]).reshape(-1, 2)
            centres, nfe = c1, len(c1)
        X = empty
        if os.path.exists(sph1):
            sph = _read(sph1)
            springs = _read(os.path.join(last, "springs.vtp"))
            X = _reference_points(sph)
            x = vtk_to_numpy(sph.GetPoints().GetData())[:, :2]
            pairs = vtk_to_numpy(springs.GetLines().GetConnectivityArray()).reshape(-1, 2)
            broken = vtk_to_numpy(springs.GetCellData().GetArray("broken")) > 0.5
            r0 = np.linalg.norm(X[pairs[:, 0]] - X[pairs[:, 1]], axis=1)
            r = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
            self.dx = r0.min()  # the lattice spacing: the shortest spring
            self.support = 2 * smoothing_length_factor * self.dx
            apart = ~broken & (r >= self.support)
            mid = 0.5 * (X[pairs[:, 0]] + X[pairs[:, 1]])
            self.broken, self.separated = mid[broken], mid[apart]
        self.failed = np.vstack([self.eroded, self.broken, self.separated])

        # pieces
        self._points = np.vstack([centres, X])
        p = _Pieces(len(self._points))
        if nfe:
            first_cell = {}
            for c, nodes in enumerate(_cells(g1)):
                for n in nodes:
                    if n in first_cell:
                        p.join(c, first_cell[n])
                    else:
                        first_cell[n] = c
        if len(X):
            for a, b in pairs[~broken & ~apart]:
                p.join(nfe + a, nfe + b)
            kind = vtk_to_numpy(sph.GetPointData().GetArray("kind"))
            if nfe:
                for i in np.where(kind == 2)[0]:
                    c = np.argmin(np.sum((centres - X[i]) ** 2, axis=1))
                    p.join(nfe + i, c)
        self._piece = np.array([p.find(i) for i in range(len(self._points))])
        self.n_pieces = len(set(self._piece.tolist()))

    def piece_of(self, x, y):
        i = np.argmin((self._points[:, 0] - x) ** 2 + (self._points[:, 1] - y) ** 2)
        return self._piece[i]

    def piece_extent(self, x, y):
        """Reference x range of the piece holding (x, y)."""
        m = self._piece == self.piece_of(x, y)
        return self._points[m, 0].min(), self._points[m, 0].max()
