#!/usr/bin/python3
"""Contact pairs of a meshed friction interface, for whirl's [[contact_pairs]].

    /usr/bin/python3 scripts/contact_pairs.py DECK.inp --a PAD_FACE --b DISC_FACE --out pairs.csv
                     [--surface [--outside 0.05]] [--axis 0,0,1] [--origin 0,0,0]
                     [--direction X,Y,Z] [--tolerance 1e-6]

DECK.inp is an Abaqus/CalculiX input deck (*NODE, *ELEMENT of 8-node hexahedra C3D8,
C3D8R or C3D8I, *NSET lists or GENERATE ranges). --a names the node set of body a's
contact face (the pad), --b that of body b's (the disc). The faces of a body are the
element faces whose four nodes are all in its set.

Node to node (the default): every node of a must have a node of b within --tolerance (m),
the meshes must match on the interface. Per pair the CSV row gives (docs/fe-models.md
"Contact on a meshed interface"):

  node_a, node_b   the node ids
  area             a's tributary area: the integral of the node's bilinear shape function
                   over a's faces, m^2
  nx, ny, nz       the unit normal from a toward b: the area-weighted mean of those faces'
                   outward normals at the node
  tx, ty, tz       the sliding direction of b under a (the friction force on a is mu N t):
                   --direction, or the velocity direction of b rotating about --axis
                   through --origin (axis x (x - origin)), in either case projected onto
                   the tangent plane and normalised.

Node to surface (--surface; the meshes need not match): each node of a is projected
normally onto b's faces. The face whose bilinear (Q4) surface contains the projection is
found by a Newton iteration in its parametric coordinates (xi, eta), and the row gives the
face's four nodes with their shape-function weights N_i(xi, eta) (>= 0, sum 1):

  node_a, node_b1, w1, ..., node_b4, w4, area, nx, ny, nz, tx, ty, tz

so that whirl's gap is g = n . (u_a - sum_i w_i u_bi) and the forces on b are spread
with the same weights. The area is a's tributary area as above; the normal is b's face's
outward normal at the projection, reversed (from a toward b): the projection is along
it, so a motion of b along its own surface leaves the gap unchanged (a's normal, on a
face not parallel to b's, would read that sliding as a change of gap). The sliding
direction is as above, at a's node. A node whose projection falls outside every face of
b, or that lies off their surface, by more than --outside times the face's size (the
square root of its area) is an error listing every such node. Within it (the curved rim
of a disc, meshed with other vertices by each body) a foot outside the face is moved
onto its boundary (xi, eta clamped to [-1, 1]), so the weights stay in [0, 1]. The gap
is zero in the undeformed geometry whatever that distance, as node to node.

scripts/fe_brake.py makes its brake's pairs with the same functions.
"""
import argparse
import math
import sys

import numpy as np
from scipy.spatial import cKDTree

HEX_FACES = ((0, 1, 2, 3), (4, 7, 6, 5), (0, 4, 5, 1), (1, 5, 6, 2), (2, 6, 7, 3), (3, 7, 4, 0))
CSV_HEADER = "node_a,node_b,area,nx,ny,nz,tx,ty,tz\n"
SURFACE_HEADER = "node_a,node_b1,w1,node_b2,w2,node_b3,w3,node_b4,w4,area,nx,ny,nz,tx,ty,tz\n"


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


def quad_shape(xi, eta):
    """Bilinear shape functions of a quadrilateral (corners (-1,-1), (1,-1), (1,1), (-1,1))
    and their derivatives in xi and eta."""
    N = 0.25 * np.array([(1 - xi) * (1 - eta), (1 + xi) * (1 - eta), (1 + xi) * (1 + eta), (1 - xi) * (1 + eta)])
    dNa = 0.25 * np.array([-(1 - eta), (1 - eta), (1 + eta), -(1 + eta)])
    dNb = 0.25 * np.array([-(1 - xi), -(1 + xi), (1 + xi), (1 - xi)])
    return N, dNa, dNb


def quad_nodal_areas(xyz, quads):
    """Consistent nodal areas int N_i dA of bilinear quads (2x2 Gauss), {node: m^2};
    xyz[node id - 1] are the coordinates."""
    out = {}
    gp = np.array([-1, 1]) / math.sqrt(3.0)
    for q in quads:
        X = xyz[np.array(q) - 1]
        for a in gp:
            for b in gp:
                N, dNa, dNb = quad_shape(a, b)
                J = np.linalg.norm(np.cross(dNa @ X, dNb @ X))
                for nid, w in zip(q, N * J):
                    out[nid] = out.get(nid, 0.0) + w
    return out


def sliding(x, n, axis, origin, direction, node):
    """The unit sliding direction at the point x of node `node`, in the plane normal to n."""
    t = np.array(direction, float) if direction is not None else np.cross(axis, x - np.array(origin))
    t = t - np.dot(t, n) * n
    if not np.linalg.norm(t) > 1e-12 * max(1.0, np.linalg.norm(x)):
        raise ValueError(f"node {node}: the sliding direction is normal to the interface or zero (on the axis?)")
    return t / np.linalg.norm(t)


def a_areas(xyz, faces_a):
    """The tributary areas of body a's nodes, {node: m^2}."""
    if not faces_a:
        raise ValueError("no element face has all its nodes in body a's node set")
    return quad_nodal_areas(xyz, [q for q, _ in faces_a])


def pairs(xyz, faces_a, nodes_b, tolerance, axis=(0.0, 0.0, 1.0), origin=(0.0, 0.0, 0.0), direction=None):
    """Rows (node_a, node_b, area, n, t) of the interface; faces_a from faces_on."""
    area = a_areas(xyz, faces_a)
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
                         f"{b[idx[k]]}, {dist[k]:.3g} m): the meshes do not match on the interface "
                         "(--surface pairs a node with a face)")
    rows = []
    for na, nb in zip(a, b[idx]):
        n = normal[na] / np.linalg.norm(normal[na])
        rows.append((int(na), int(nb), area[na], *n, *sliding(xyz[na - 1], n, axis, origin, direction, na)))
    return rows


def project(X, p, iterations=30):
    """(xi, eta) of the normal projection of the point p onto the bilinear face X (4 x 3):
    Newton's method on F = ((x - p) . x_xi, (x - p) . x_eta) = 0, from the face's centre.
    None if it does not converge (or the face is degenerate)."""
    xi = np.zeros(2)
    xab = 0.25 * np.array([1.0, -1.0, 1.0, -1.0]) @ X    # d^2 x / dxi deta (x_xixi = x_etaeta = 0)
    for _ in range(iterations):
        N, dNa, dNb = quad_shape(*xi)
        r, xa, xb = N @ X - p, dNa @ X, dNb @ X
        J = np.array([[xa @ xa, xa @ xb + r @ xab], [xa @ xb + r @ xab, xb @ xb]])
        try:
            step = np.linalg.solve(J, [r @ xa, r @ xb])
        except np.linalg.LinAlgError:     # a degenerate face
            return None
        xi -= step
        if np.abs(step).max() < 1e-14 and np.abs(xi).max() < 1e3:
            return xi
    return None


def surface_pairs(xyz, faces_a, faces_b, outside=0.05, axis=(0.0, 0.0, 1.0), origin=(0.0, 0.0, 0.0),
                  direction=None, candidates=16):
    """Node-to-surface rows (node_a, [(node_b_i, w_i)] * 4, area, n, t); faces from faces_on."""
    area = a_areas(xyz, faces_a)
    if not faces_b:
        raise ValueError("no element face has all its nodes in body b's node set")
    quads = np.array([q for q, _ in faces_b])
    outward = np.array([v for _, v in faces_b])
    size = np.sqrt(np.linalg.norm(outward, axis=1))
    _, near = cKDTree(xyz[quads - 1].mean(axis=1)).query(xyz[np.array(sorted(area)) - 1], k=min(candidates, len(quads)))
    rows, missed = [], []
    for na, faces in zip(sorted(area), near):
        p = xyz[na - 1]
        best = None
        for f in np.atleast_1d(faces):
            X = xyz[quads[f] - 1]
            xi = project(X, p)
            if xi is None:
                continue
            xi = np.clip(np.where(np.abs(np.abs(xi) - 1.0) < 1e-10, np.sign(xi), xi), -1.0, 1.0)
            N, dNa, dNb = quad_shape(*xi)
            dist = np.linalg.norm(p - N @ X)       # to the foot, or to the nearest boundary point outside the face
            if best is None or dist < best[0]:
                best = (dist, f, N, dNa, dNb)
        if best is None or best[0] > outside * size[best[1]]:
            missed.append((na, best[0] / size[best[1]] if best else math.inf))
            continue
        _, f, N, dNa, dNb = best
        X = xyz[quads[f] - 1]
        m = np.cross(dNa @ X, dNb @ X)
        n = -m / np.linalg.norm(m) * np.sign(m @ outward[f])     # b's inward normal: from a toward b
        rows.append((int(na), *[x for pair in zip(map(int, quads[f]), N) for x in pair], area[na], *n,
                     *sliding(p, n, axis, origin, direction, na)))
    if missed:
        raise ValueError(f"{len(missed)} node(s) of body a lie on no face of body b (farther than --outside "
                         f"{outside:g} face sizes from every face): " +
                         ", ".join(f"{n} ({o:.3g} face sizes)" for n, o in missed))
    return rows


def write_csv(path, rows):
    """The CSV of pairs or surface_pairs rows (the header by the row's length)."""
    with open(path, "w") as f:
        f.write(CSV_HEADER if not rows or len(rows[0]) == 9 else SURFACE_HEADER)
        for r in rows:
            f.write(",".join("%d" % x if isinstance(x, int) else "%.16e" % x for x in r) + "\n")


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
    ap.add_argument("--tolerance", type=float, default=1e-6, help="largest distance of paired nodes (m), node to node")
    ap.add_argument("--surface", action="store_true",
                    help="pair each node of a with a point of a face of b (node to surface: the meshes need not match)")
    ap.add_argument("--outside", type=float, default=0.05,
                    help="with --surface: how far a node may lie from the nearest face of b (outside it, or off "
                         "its surface), in face sizes (default 0.05)")
    a = ap.parse_args()
    try:
        xyz, nsets, hexes = read_inp(a.deck)
        for s in (a.a, a.b):
            if s.upper() not in nsets:
                raise ValueError(f"{a.deck}: no *NSET named {s} (sets: {', '.join(sorted(nsets)) or 'none'})")
        faces_a = faces_on(xyz, hexes, nsets[a.a.upper()])
        if a.surface:
            rows = surface_pairs(xyz, faces_a, faces_on(xyz, hexes, nsets[a.b.upper()]), a.outside, a.axis, a.origin,
                                 a.direction)
        else:
            rows = pairs(xyz, faces_a, nsets[a.b.upper()], a.tolerance, a.axis, a.origin, a.direction)
    except (OSError, ValueError) as e:
        sys.exit(f"contact_pairs.py: {e}")
    write_csv(a.out, rows)
    print(f"{len(rows)} pairs, total area {sum(r[-7] for r in rows):.6g} m^2 -> {a.out}")


if __name__ == "__main__":
    main()
