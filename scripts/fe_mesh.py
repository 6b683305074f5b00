"""Structured hexahedral mesh of the pad-on-disc brake by gmsh (used by scripts/fe_brake.py).

The disc (ri <= r <= ro, 0 <= z <= h) and each pad (rp <= r <= ro over the pad's angle, a
lining then a backplate) are meshed as polar grids: gmsh's built-in kernel makes the annulus
of quadrilateral patches (rings split at r = rp, sectors split at the pad's edges and so that
no arc exceeds 180 degrees), each patch transfinite and recombined into quadrilaterals, then
extruded in z in layers into 8-node hexahedra (gmsh type 5, CalculiX C3D8: nodes 1-4 on one
face counter-clockwise, 5-8 above them). The disc and every pad are separate gmsh models, so
that a pad's contact-face nodes coincide with the disc's face nodes in position but are
distinct nodes (fe_brake.py pairs them by position). With d["pad_nr"], d["pad_nt"] (fe_brake.py
--pad-mesh-ratio) the pad has its own numbers of radial and angular cells instead of the
disc's, and its contact-face nodes do not coincide with the disc's (paired node to surface).
`serendipity` makes the mesh quadratic (CalculiX C3D20: a node at the middle of each edge).
"""
import math

import gmsh
import numpy as np

from contact_pairs import HEX_EDGES


class Mesh:
    def __init__(self):
        self.xyz = []          # node coordinates, node id = index + 1
        self.elsets = {}       # name -> list of 8-tuples of node ids

    def add(self, tags, coords):
        """Adds gmsh nodes; returns {gmsh tag: node id}."""
        first = len(self.xyz) + 1
        self.xyz.extend(coords)
        return {int(t): first + k for k, t in enumerate(tags)}


def _patches(r_edges, r_cells, th_edges, th_cells, z, closed):
    """Transfinite quadrilateral patches of the polar grid at height z; returns their surface tags."""
    geo = gmsh.model.geo
    centre = geo.addPoint(0.0, 0.0, z)
    npts = len(th_edges) - 1 if closed else len(th_edges)   # closed: the last edge is the first
    pts = [[geo.addPoint(r * math.cos(t), r * math.sin(t), z) for t in th_edges[:npts]] for r in r_edges]
    col = lambda j: j % npts if closed else j
    radial = [[geo.addLine(pts[i][j], pts[i + 1][j]) for j in range(npts)] for i in range(len(r_edges) - 1)]
    arcs = [[geo.addCircleArc(pts[i][j], centre, pts[i][col(j + 1)]) for j in range(len(th_cells))]
            for i in range(len(r_edges))]
    surfaces = []
    for i, nr in enumerate(r_cells):
        for j, nt in enumerate(th_cells):
            loop = geo.addCurveLoop([radial[i][j], arcs[i + 1][j], -radial[i][col(j + 1)], -arcs[i][j]])
            s = geo.addPlaneSurface([loop])
            for c in (radial[i][j], radial[i][col(j + 1)]):
                geo.mesh.setTransfiniteCurve(c, nr + 1)
            for c in (arcs[i][j], arcs[i + 1][j]):
                geo.mesh.setTransfiniteCurve(c, nt + 1)
            geo.mesh.setTransfiniteSurface(s)
            geo.mesh.setRecombine(2, s)
            surfaces.append(s)
    return surfaces


def _extrude(surfaces, dz, layers):
    """Extrudes the surfaces by dz in `layers` hexahedral layers; returns (top surfaces, volumes)."""
    tops, vols = [], []
    for s in surfaces:
        out = gmsh.model.geo.extrude([(2, s)], 0.0, 0.0, dz, numElements=[layers], recombine=True)
        tops.append(out[0][1])
        vols.append(out[1][1])
    return tops, vols


def _hexahedra(mesh, ids, volumes):
    """The 8-node hexahedra of the gmsh volumes, positively oriented, as node ids."""
    out = []
    for v in volumes:
        types, _, nodes = gmsh.model.mesh.getElements(3, v)
        if list(types) != [5]:
            raise RuntimeError(f"gmsh made elements of types {list(types)} in volume {v}, not 8-node hexahedra")
        for e in np.asarray(nodes[0], dtype=np.int64).reshape(-1, 8):
            h = [ids[int(t)] for t in e]
            x = np.array([mesh.xyz[n - 1] for n in (h[0], h[1], h[3], h[4])])
            if np.dot(np.cross(x[1] - x[0], x[2] - x[0]), x[3] - x[0]) < 0:   # extruded downwards
                h = h[4:] + h[:4]
            out.append(tuple(h))
    return out


def _mesh_model(name, build):
    """Runs build() in a fresh gmsh model, meshes it in 3D, returns (tags, coords, build's result)."""
    gmsh.model.add(name)
    result = build()
    gmsh.model.geo.synchronize()
    gmsh.model.mesh.generate(3)
    tags, coords, _ = gmsh.model.mesh.getNodes()
    used = np.unique(np.concatenate([np.asarray(n) for n in gmsh.model.mesh.getElements(3)[2]]))
    keep = np.isin(tags, used)      # not the arcs' centre points, which belong to no element
    return np.asarray(tags)[keep], np.asarray(coords).reshape(-1, 3)[keep], result


def sector_edges(nt, m, th0):
    """Angular patch edges and cells: the pad's m cells from th0, the other nt - m cells in
    sectors of at most 170 degrees."""
    rest = nt - m
    k = max(2, math.ceil(rest * 360.0 / nt / 170.0))
    cells = [m] + [rest // k + (1 if j < rest % k else 0) for j in range(k)]
    edges = th0 + 2 * math.pi * np.concatenate([[0], np.cumsum(cells)]) / nt
    return list(edges), cells


def build(d, g, pads, free_disc):
    """The brake's mesh (Mesh) and what fe_brake.py needs of it: the clamped nodes (r = ri),
    and per pad its back-face and contact-face quadrilaterals, normal and the disc face's nodes."""
    nt = d["nt"]
    m = max(1, round(nt * g["pad_angle_deg"] / 360.0))      # the pad spans m angular cells
    th0 = -math.pi * m / nt
    mesh = Mesh()
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        th_edges, th_cells = sector_edges(nt, m, th0)

        def disc():
            return _extrude(_patches([g["ri"], g["rp"], g["ro"]], [d["nr1"], d["nr2"]], th_edges, th_cells, 0.0,
                                     True), g["h"], d["nz"])[1]
        tags, xyz, vols = _mesh_model("disc", disc)
        ids = mesh.add(tags, xyz)
        mesh.elsets["DISC"] = _hexahedra(mesh, ids, vols)
        disc_nodes = np.array(sorted(ids.values()))
        X = np.array(mesh.xyz)
        tol = 1e-9 * g["ro"]
        info = dict(clamp=[int(n) for n in disc_nodes if abs(np.hypot(*X[n - 1, :2]) - g["ri"]) < tol],
                    pads=[], pad_angle_deg=360.0 * m / nt)
        if free_disc:
            return mesh, info
        for p in range(pads):
            z0, sign = (g["h"], 1.0) if p == 0 else (0.0, -1.0)   # the contact face, the pad's side

            def pad():   # the disc's r/theta cells, or d["pad_nr"] x d["pad_nt"] (a non-matching mesh)
                s = _patches([g["rp"], g["ro"]], [d.get("pad_nr", d["nr2"])], th_edges[:2], [d.get("pad_nt", m)], z0,
                             False)
                top, lining = _extrude(s, sign * g["tl"], d["nzl"])
                return lining, _extrude(top, sign * g["tb"], d["nzb"])[1]
            tags, xyz, (lining, backplate) = _mesh_model(f"pad{p + 1}", pad)
            ids = mesh.add(tags, xyz)
            mesh.elsets[f"LINING{p + 1}"] = _hexahedra(mesh, ids, lining)
            mesh.elsets[f"BACKPLATE{p + 1}"] = _hexahedra(mesh, ids, backplate)
            X = np.array(mesh.xyz)
            on = lambda els, z: [f for e in els for f in (e[:4], e[4:]) if all(abs(X[n - 1, 2] - z) < tol for n in f)]
            info["pads"].append(dict(back=on(mesh.elsets[f"BACKPLATE{p + 1}"], z0 + sign * g["tp"]),
                                     contact=on(mesh.elsets[f"LINING{p + 1}"], z0),
                                     normal=np.array((0.0, 0.0, -sign)),
                                     disc_face=[int(n) for n in disc_nodes if abs(X[n - 1, 2] - z0) < tol]))
        return mesh, info
    finally:
        gmsh.finalize()


def serendipity(mesh, info):
    """The mesh and info of build() made quadratic, in place: a node at the midpoint of every
    element edge (on the chord of a curved edge), shared by the elements of a body; each
    hexahedron gets its 12 mid-side nodes in CalculiX's C3D20 order (those of the edges
    1-2, 2-3, 3-4, 4-1, 5-6, 6-7, 7-8, 8-5, 1-5, 2-6, 3-7, 4-8), each face of info its 4
    (corners, then the mid-sides of its edges in cycle), and a node set of info (the clamp,
    each disc face) the mid-sides of the edges whose both ends it holds."""
    middle = {}

    def mid(a, b):
        key = (min(a, b), max(a, b))
        if key not in middle:
            mesh.xyz.append(0.5 * (np.asarray(mesh.xyz[a - 1]) + np.asarray(mesh.xyz[b - 1])))
            middle[key] = len(mesh.xyz)
        return middle[key]

    for name, els in mesh.elsets.items():
        mesh.elsets[name] = [tuple(e) + tuple(mid(e[i], e[j]) for i, j in HEX_EDGES) for e in els]

    def face(q):
        return tuple(q) + tuple(mid(q[k], q[(k + 1) % 4]) for k in range(4))

    def node_set(ids):
        ids = set(ids)
        return sorted(ids | {m for (a, b), m in middle.items() if a in ids and b in ids})
    info["clamp"] = node_set(info["clamp"])
    for pad in info["pads"]:
        pad["back"], pad["contact"] = [face(q) for q in pad["back"]], [face(q) for q in pad["contact"]]
        pad["disc_face"] = node_set(pad["disc_face"])
