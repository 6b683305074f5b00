#!/usr/bin/python3
"""Node-to-node contact pairs of a meshed friction interface, for whirl's [[contact_pairs]].

    /usr/bin/python3 scripts/contact_pairs.py DECK.inp --a PAD_FACE --b DISC_FACE --out pairs.csv
                     [--axis 0,0,1] [--origin 0,0,0] [--direction X,Y,Z] [--tolerance 1e-6]

DECK.inp is an Abaqus/CalculiX input deck (*NODE, *ELEMENT of 8-node hexahedra C3D8 or
C3D8R, *NSET lists or GENERATE ranges). --a names the node set of body a's contact face
(the pad), --b that of body b's (the disc); every node of a must have a node of b within
--tolerance (m): the meshes must match on the interface (node-to-surface pairing is not
done). Per pair the CSV row gives (docs/fe-models.md "Contact on a meshed interface"):

  node_a, node_b   the node ids
  area             a's tributary area: the integral of the node's bilinear shape function
                   over a's faces (the element faces whose four nodes are all in --a), m^2
  nx, ny, nz       the unit normal from a toward b: the area-weighted mean of those faces'
                   outward normals at the node
  tx, ty, tz       the sliding direction of b under a (the friction force on a is mu N t):
                   --direction, or the velocity direction of b rotating about --axis
                   through --origin (axis x (x - origin)), in either case projected onto
                   the tangent plane and normalised.

scripts/fe_brake.py makes its brake's pairs with the same functions.
"""
import argparse
import math
import sys

import numpy as np
from scipy.spatial import cKDTree

HEX_FACES = ((0, 1, 2, 3), (4, 7, 6, 5), (0, 4, 5, 1), (1, 5, 6, 2), (2, 6, 7, 3), (3, 7, 4, 0))
CSV_HEADER = "node_a,node_b,area,nx,ny,nz,tx,ty,tz\n"


def quad_nodal_areas(xyz, quads):
    """Consistent nodal areas int N_i dA of bilinear quads (2x2 Gauss), {node: m^2};
    xyz[node id - 1] are the coordinates."""
    out = {}
    gp = np.array([-1, 1]) / math.sqrt(3.0)
    for q in quads:
        X = xyz[np.array(q) - 1]
        for a in gp:
            for b in gp:
                N = 0.25 * np.array([(1 - a) * (1 - b), (1 + a) * (1 - b), (1 + a) * (1 + b), (1 - a) * (1 + b)])
                dNa = 0.25 * np.array([-(1 - b), (1 - b), (1 + b), -(1 + b)])
                dNb = 0.25 * np.array([-(1 - a), -(1 + a), (1 + a), (1 - a)])
                J = np.linalg.norm(np.cross(dNa @ X, dNb @ X))
                for nid, w in zip(q, N * J):
                    out[nid] = out.get(nid, 0.0) + w
    return out


def faces_on(xyz, hexahedra, nodes):
    """The faces of the hexahedra whose four nodes are all in `nodes`, each with its outward
    normal times its area: [(quad, normal vector)]."""
    nodes = set(nodes)
    out = []
    for e in hexahedra:
        centre = xyz[np.array(e) - 1].mean(axis=0)
        for f in HEX_FACES:
            q = tuple(e[i] for i in f)
            if all(n in nodes for n in q):
                X = xyz[np.array(q) - 1]
                v = 0.5 * np.cross(X[2] - X[0], X[3] - X[1])      # area times unit normal
                out.append((q, -v if np.dot(v, X.mean(axis=0) - centre) < 0 else v))
    return out


def pairs(xyz, faces_a, nodes_b, tolerance, axis=(0.0, 0.0, 1.0), origin=(0.0, 0.0, 0.0), direction=None):
    """Rows (node_a, node_b, area, n, t) of the interface; faces_a from faces_on."""
    if not faces_a:
        raise ValueError("no element face has all its nodes in body a's node set")
    area = quad_nodal_areas(xyz, [q for q, _ in faces_a])
    normal = {}
    for q, v in faces_a:
        for n in q:
            normal[n] = normal.get(n, 0.0) + v
    a = np.array(sorted(area))
    b = np.array(sorted(set(nodes_b)))
    dist, idx = cKDTree(xyz[b - 1]).query(xyz[a - 1])
    if dist.max() > tolerance:
        k = int(np.argmax(dist))
        raise ValueError(f"node {a[k]} of body a has no node of body b within {tolerance:g} m (nearest: node "
                         f"{b[idx[k]]}, {dist[k]:.3g} m): the meshes do not match on the interface")
    rows = []
    for na, nb in zip(a, b[idx]):
        n = normal[na] / np.linalg.norm(normal[na])
        t = np.array(direction, float) if direction is not None else np.cross(axis, xyz[na - 1] - np.array(origin))
        t = t - np.dot(t, n) * n
        if not np.linalg.norm(t) > 1e-12 * max(1.0, np.linalg.norm(xyz[na - 1])):
            raise ValueError(f"node {na}: the sliding direction is normal to the interface or zero (on the axis?)")
        rows.append((int(na), int(nb), area[na], *n, *(t / np.linalg.norm(t))))
    return rows


def write_csv(path, rows):
    with open(path, "w") as f:
        f.write(CSV_HEADER)
        for r in rows:
            f.write("%d,%d,%.16e,%.16e,%.16e,%.16e,%.16e,%.16e,%.16e\n" % r)


def read_inp(path):
    """(xyz indexed by node id - 1, {NSET name: node ids}, [8-node hexahedra]) of a deck."""
    nodes, nsets, hexes = {}, {}, []
    block, name, generate = None, None, False
    with open(path) as f:
        for lineno, raw in enumerate(f, 1):
            line = raw.strip()
            if not line or line.startswith("**"):
                continue
            if line.startswith("*"):
                words = [w.strip() for w in line.split(",")]
                key = words[0].upper()
                opts = {w.split("=")[0].strip().upper(): w.split("=", 1)[1].strip() if "=" in w else ""
                        for w in words[1:]}
                block = None
                if key == "*NODE":
                    block = "node"
                elif key == "*NSET":
                    block, name, generate = "nset", opts.get("NSET", "").upper(), "GENERATE" in opts
                    nsets.setdefault(name, [])
                elif key == "*ELEMENT":
                    if opts.get("TYPE", "").upper() not in ("C3D8", "C3D8R", "C3D8I"):
                        block = "other"
                    else:
                        block = "hex"
                continue
            fields = [x for x in line.replace(",", " ").split()]
            try:
                if block == "node":
                    nodes[int(fields[0])] = [float(x) for x in fields[1:4]]
                elif block == "nset":
                    if generate:
                        first, last, step = (int(x) for x in (fields + ["1"])[:3])
                        nsets[name].extend(range(first, last + 1, step))
                    else:
                        nsets[name].extend(int(x) for x in fields)
                elif block == "hex":
                    hexes.append(tuple(int(x) for x in fields[1:9]))
            except ValueError as e:
                raise ValueError(f"{path}:{lineno}: {e}") from None
    if not nodes:
        raise ValueError(f"{path}: no *NODE block")
    n = max(nodes)
    xyz = np.full((n, 3), np.nan)
    for k, v in nodes.items():
        xyz[k - 1] = v
    return xyz, nsets, hexes


def vector(text):
    v = [float(x) for x in text.split(",")]
    if len(v) != 3:
        raise argparse.ArgumentTypeError(f"'{text}': three comma-separated numbers expected")
    return v


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("deck", help="Abaqus/CalculiX input deck (.inp)")
    ap.add_argument("--a", required=True, help="node set of body a's contact face (the pad)")
    ap.add_argument("--b", required=True, help="node set of body b's contact face (the disc)")
    ap.add_argument("--out", required=True, help="the CSV of pairs to write")
    ap.add_argument("--axis", type=vector, default=[0.0, 0.0, 1.0], help="rotation axis of body b (default 0,0,1)")
    ap.add_argument("--origin", type=vector, default=[0.0, 0.0, 0.0], help="a point of the axis (m)")
    ap.add_argument("--direction", type=vector, help="a fixed sliding direction instead of the rotation")
    ap.add_argument("--tolerance", type=float, default=1e-6, help="largest distance of paired nodes (m)")
    a = ap.parse_args()
    try:
        xyz, nsets, hexes = read_inp(a.deck)
        for s in (a.a, a.b):
            if s.upper() not in nsets:
                raise ValueError(f"{a.deck}: no *NSET named {s} (sets: {', '.join(sorted(nsets)) or 'none'})")
        rows = pairs(xyz, faces_on(xyz, hexes, nsets[a.a.upper()]), nsets[a.b.upper()], a.tolerance, a.axis,
                     a.origin, a.direction)
    except (OSError, ValueError) as e:
        sys.exit(f"contact_pairs.py: {e}")
    write_csv(a.out, rows)
    print(f"{len(rows)} pairs, total area {sum(r[2] for r in rows):.6g} m^2 -> {a.out}")


if __name__ == "__main__":
    main()
