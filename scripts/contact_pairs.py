#!/usr/bin/python3
"""Contact pairs of a meshed friction interface, for whirl's [[contact_pairs]].

    /usr/bin/python3 scripts/contact_pairs.py DECK.inp --a PAD_FACE --b DISC_FACE --out pairs.csv
                     [--surface | --segment] [--outside 0.05] [--axis 0,0,1] [--origin 0,0,0]
                     [--direction X,Y,Z] [--tolerance 1e-6]

DECK.inp is an Abaqus/CalculiX input deck: *NODE, *NSET lists or GENERATE ranges, and
*ELEMENT blocks of solids, linear or quadratic: tetrahedra C3D4 and C3D10, wedges C3D6 and
C3D15, hexahedra C3D8, C3D8R, C3D8I, C3D20 and C3D20R (other element types are skipped).
--a names the node set of body a's contact face (the pad), --b that of body b's (the
disc). The faces of a body are the element faces whose nodes (corners and mid-sides) are
all in its set: triangles of 3 or 6 nodes, quadrilaterals of 4 or 8.

Node to node (the default): every node of a must have a node of b within --tolerance (m),
the meshes must match on the interface. Per pair the CSV row gives (docs/fe-models.md
"Contact on a meshed interface"):

  node_a, node_b   the node ids
  area             a's tributary area, m^2: on linear faces the integral of the node's
                   shape function over a's faces; on quadratic faces, whose corners that
                   integral leaves zero or negative, the faces' areas shared in the ratio
                   of the integrals of the squared shape functions (nodal_areas)
  nx, ny, nz       the unit normal from a toward b: the area-weighted mean of those faces'
                   outward normals (from their corners) at the node
  tx, ty, tz       the sliding direction of b under a (the friction force on a is mu N t):
                   --direction, or the velocity direction of b rotating about --axis
                   through --origin (axis x (x - origin)), in either case projected onto
                   the tangent plane and normalised.

Node to surface (--surface; the meshes need not match): each node of a is projected
normally onto b's faces. The face whose surface (interpolated by its shape functions)
contains the projection is found by a Newton iteration in its parametric coordinates
(xi, eta), and the row gives the face's nodes with their shape-function weights
N_i(xi, eta) (sum 1; in [0, 1] on a linear face, in [-1/4, 1] on a quadratic one):

  node_a, node_b1, w1, ..., node_bK, wK, area, nx, ny, nz, tx, ty, tz

with K the most nodes of b's faces (a smaller face's unused slots are node 0, weight 0)
so that whirl's gap is g = n . (u_a - sum_i w_i u_bi) and the forces on b are spread
with the same weights. The area is a's tributary area as above; the normal is b's face's
outward normal at the projection, reversed (from a toward b): the projection is along
it, so a motion of b along its own surface leaves the gap unchanged (a's normal, on a
face not parallel to b's, would read that sliding as a change of gap). The sliding
direction is as above, at a's node. A node whose projection falls outside every face of
b, or that lies off their surface, by more than --outside times the face's size (the
square root of its area) is an error listing every such node. Within it (the curved rim
of a disc, meshed with other vertices by each body) a foot outside the face is moved
onto its boundary (xi, eta clamped to [-1, 1] on a quadrilateral, to the nearest point of
the reference triangle on a triangle). The gap
is zero in the undeformed geometry whatever that distance, as node to node.

Surface to surface (--segment; the meshes need not match): a pair per quadrature point of
a's faces (CONTACT_RULES: 2 x 2 Gauss points on a quadrilateral of 4 or 8 nodes, 3 points
on a triangle), projected onto b's faces as above:

  node_a1, wa1, ..., node_aJ, waJ, node_b1, wb1, ..., node_bK, wbK, area, nx, ny, nz, tx, ty, tz

a's face's nodes with their shape functions at the point (J the most nodes of a's faces),
b's as above, and the area the point's quadrature weight times the face's Jacobian (they sum
to a's faces' area). The gap is g = n . (sum_j wa_j u_aj - sum_i wb_i u_bi): the contact
stress is the law of the gap at each point, and the nodal forces are consistent on both
sides. On quadratic faces this is what nodal pairs cannot be: a uniform compression there
needs negative corner forces (the consistent shares of a uniform pressure), which a nodal
pair can only give by pulling.

scripts/fe_brake.py makes its brake's pairs with the same functions.
"""
import argparse
import math
import sys

import numpy as np
from scipy.spatial import cKDTree

# The corner faces of each solid, in the local node numbers of Abaqus and CalculiX (0-based),
# and the mid-side node of each edge of the quadratic ones; a solid is known by its node count.
HEX_FACES = ((0, 1, 2, 3), (4, 7, 6, 5), (0, 4, 5, 1), (1, 5, 6, 2), (2, 6, 7, 3), (3, 7, 4, 0))
TET_FACES = ((0, 1, 2), (0, 3, 1), (1, 3, 2), (2, 3, 0))
WEDGE_FACES = ((0, 1, 2), (3, 5, 4), (0, 3, 4, 1), (1, 4, 5, 2), (2, 5, 3, 0))
HEX_EDGES = ((0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4), (0, 4), (1, 5), (2, 6), (3, 7))
TET_EDGES = ((0, 1), (1, 2), (2, 0), (0, 3), (1, 3), (2, 3))
WEDGE_EDGES = ((0, 1), (1, 2), (2, 0), (3, 4), (4, 5), (5, 3), (0, 3), (1, 4), (2, 5))
SOLIDS = {  # node count: (element types, corner faces, edges whose mid-side nodes follow the corners)
    4: (("C3D4",), TET_FACES, ()), 10: (("C3D10",), TET_FACES, TET_EDGES),
    6: (("C3D6",), WEDGE_FACES, ()), 15: (("C3D15",), WEDGE_FACES, WEDGE_EDGES),
    8: (("C3D8", "C3D8R", "C3D8I"), HEX_FACES, ()), 20: (("C3D20", "C3D20R"), HEX_FACES, HEX_EDGES),
}
ELEMENT_NODES = {t: n for n, (types, _, _) in SOLIDS.items() for t in types}
CSV_HEADER = "node_a,node_b,area,nx,ny,nz,tx,ty,tz\n"


def surface_header(slots):
    """The node-to-surface header of `slots` face nodes."""
    return "node_a," + ",".join(f"node_b{k},w{k}" for k in range(1, slots + 1)) + ",area,nx,ny,nz,tx,ty,tz\n"


def solid_faces(element):
    """The faces of a solid (its node ids), each its corners in cycle then, on a quadratic
    solid, the mid-side nodes of its edges in the same cycle (3, 4, 6 or 8 nodes)."""
    _, faces, edges = SOLIDS[len(element)]
    mid = {frozenset(e): len(element) - len(edges) + k for k, e in enumerate(edges)} if edges else {}
    out = []
    for f in faces:
        local = list(f) + ([mid[frozenset((f[i], f[(i + 1) % len(f)]))] for i in range(len(f))] if mid else [])
        out.append(tuple(element[i] for i in local))
    return out


def area_vector(X):
    """A face's area times its unit normal, from its corners (exact for a flat face)."""
    if len(X) in (3, 6):
        return 0.5 * np.cross(X[1] - X[0], X[2] - X[0])
    return 0.5 * np.cross(X[2] - X[0], X[3] - X[1])


def faces_on(xyz, elements, nodes):
    """The faces of the solids (node tuples of any type of SOLIDS) whose nodes are all in
    `nodes`, each with its outward normal times its area: [(face, normal vector)]."""
    nodes = set(nodes)
    out = []
    for e in elements:
        centre = xyz[np.array(e) - 1].mean(axis=0)
        for q in solid_faces(e):
            if all(n in nodes for n in q):
                X = xyz[np.array(q) - 1]
                v = area_vector(X)
                out.append((q, -v if np.dot(v, X.mean(axis=0) - centre) < 0 else v))
    return out


def shape(k, xi, eta):
    """The shape functions of a face of k nodes at (xi, eta), and their derivatives in xi and
    eta. Triangles (3, 6): corners (0, 0), (1, 0), (0, 1), then the mid-sides of the edges
    1-2, 2-3, 3-1. Quadrilaterals (4, 8): corners (-1, -1), (1, -1), (1, 1), (-1, 1), then
    the mid-sides of 1-2, 2-3, 3-4, 4-1 (the serendipity element)."""
    if k in (3, 6):
        L = np.array([1.0 - xi - eta, xi, eta])
        La, Lb = np.array([-1.0, 1.0, 0.0]), np.array([-1.0, 0.0, 1.0])
        if k == 3:
            return L, La, Lb
        i, j = np.array([0, 1, 2]), np.array([1, 2, 0])
        N = np.r_[L * (2 * L - 1), 4 * L[i] * L[j]]
        dN = [np.r_[(4 * L - 1) * D, 4 * (D[i] * L[j] + L[i] * D[j])] for D in (La, Lb)]
        return N, dN[0], dN[1]
    c = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    a, b = 1 + xi * c[:, 0], 1 + eta * c[:, 1]
    if k == 4:
        return 0.25 * a * b, 0.25 * c[:, 0] * b, 0.25 * a * c[:, 1]
    s = xi * c[:, 0] + eta * c[:, 1] - 1
    N = np.r_[0.25 * a * b * s, 0.5 * (1 - xi * xi) * (1 - eta), 0.5 * (1 + xi) * (1 - eta * eta),
              0.5 * (1 - xi * xi) * (1 + eta), 0.5 * (1 - xi) * (1 - eta * eta)]
    dNa = np.r_[0.25 * c[:, 0] * b * (s + a), -xi * (1 - eta), 0.5 * (1 - eta * eta), -xi * (1 + eta),
                -0.5 * (1 - eta * eta)]
    dNb = np.r_[0.25 * a * c[:, 1] * (s + b), -0.5 * (1 - xi * xi), -eta * (1 + xi), 0.5 * (1 - xi * xi),
                -eta * (1 - xi)]
    return N, dNa, dNb


# Quadrature on the reference faces: Dunavant's 6-point rule on the triangle (exact to degree
# 4), Gauss's 2 x 2 (bilinear faces) and 3 x 3 (serendipity faces) on the square.
_A, _B = 0.445948490915965, 0.091576213509771
TRIANGLE_RULE = [(x, y, 0.5 * w) for (x, y), w in zip(
    [(_A, _A), (1 - 2 * _A, _A), (_A, 1 - 2 * _A), (_B, _B), (1 - 2 * _B, _B), (_B, 1 - 2 * _B)],
    [0.223381589678011] * 3 + [0.109951743655322] * 3)]
GAUSS2 = [(x, y, 1.0) for x in (-1 / math.sqrt(3.0), 1 / math.sqrt(3.0)) for y in (-1 / math.sqrt(3.0), 1 / math.sqrt(3.0))]
GAUSS3 = [(x, y, wx * wy) for x, wx in zip((-math.sqrt(0.6), 0.0, math.sqrt(0.6)), (5 / 9, 8 / 9, 5 / 9))
          for y, wy in zip((-math.sqrt(0.6), 0.0, math.sqrt(0.6)), (5 / 9, 8 / 9, 5 / 9))]
RULES = {3: TRIANGLE_RULE, 6: TRIANGLE_RULE, 4: GAUSS2, 8: GAUSS3}


def nodal_areas(xyz, faces, consistent=False):
    """The nodes' tributary areas on faces of 3, 4, 6 or 8 nodes, {node: m^2}; xyz[node id - 1]
    are the coordinates. A linear face, or any face with `consistent`, gives each node
    int N_i dA: its consistent share of a uniform pressure. A quadratic face's consistent
    shares are zero (triangle) or negative (serendipity) at its corners, which no contact
    point can take: without `consistent` it gives each node the face's area in the ratio of
    int N_i^2 dA instead (the lumping of Hinton, Rock and Zienkiewicz), positive and summing
    to the face's area."""
    out = {}
    for q in faces:
        X = xyz[np.array(q) - 1]
        lumped = len(q) in (6, 8) and not consistent
        share, total = np.zeros(len(q)), 0.0
        for xi, eta, w in RULES[len(q)]:
            N, dNa, dNb = shape(len(q), xi, eta)
            J = w * np.linalg.norm(np.cross(dNa @ X, dNb @ X))
            share += (N * N if lumped else N) * J
            total += J
        if lumped:
            share *= total / share.sum()
        for nid, a in zip(q, share):
            out[nid] = out.get(nid, 0.0) + a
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
    return nodal_areas(xyz, [q for q, _ in faces_a])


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


def clamp(k, xi):
    """The parametric point xi of a face of k nodes moved onto the face where it lies outside:
    into [-1, 1]^2 for a quadrilateral, onto the nearest point of the reference triangle."""
    if k in (4, 8):
        return np.clip(np.where(np.abs(np.abs(xi) - 1.0) < 1e-10, np.sign(xi), xi), -1.0, 1.0)
    xi = np.where(np.abs(xi) < 1e-10, 0.0, xi)
    excess = xi.sum() - 1.0
    if excess > 1e-10:                  # beyond the hypotenuse: onto it
        xi = xi - 0.5 * excess
    xi = np.maximum(xi, 0.0)
    return xi / max(1.0, xi.sum())


def project(X, p, iterations=30):
    """The parametric point (xi, eta) of the normal projection of the point p onto the face X
    (k x 3, k = 3, 4, 6 or 8 nodes; shape): Newton's method on
    F = ((x - p) . x_xi, (x - p) . x_eta) = 0 from the face's centre, the second derivatives
    of x by central differences of the first (exact, to round-off, for these faces). None if
    it does not converge (or the face is degenerate)."""
    k = len(X)
    xi = np.full(2, 1.0 / 3.0) if k in (3, 6) else np.zeros(2)
    h = 1e-4
    # About the face's centre: the residual's round-off is then that of the face's size, not of
    # the distance to the origin (on a fine mesh of a disc of radius 0.2 m, 5e-3 faces left the
    # steps at 1e-14 and the iteration unconverged).
    centre = X.mean(axis=0)
    X, p = X - centre, p - centre

    def tangents(a, b):
        _, dNa, dNb = shape(k, a, b)
        return dNa @ X, dNb @ X

    for _ in range(iterations):
        N, dNa, dNb = shape(k, *xi)
        r, xa, xb = N @ X - p, dNa @ X, dNb @ X
        (xa1, xb1), (xa0, xb0) = tangents(xi[0] + h, xi[1]), tangents(xi[0] - h, xi[1])
        (xa3, xb3), (xa2, xb2) = tangents(xi[0], xi[1] + h), tangents(xi[0], xi[1] - h)
        xaa, xab, xbb = (xa1 - xa0) / (2 * h), 0.25 * (xb1 - xb0 + xa3 - xa2) / h, (xb3 - xb2) / (2 * h)
        J = np.array([[xa @ xa + r @ xaa, xa @ xb + r @ xab], [xa @ xb + r @ xab, xb @ xb + r @ xbb]])
        try:
            step = np.linalg.solve(J, [r @ xa, r @ xb])
        except np.linalg.LinAlgError:     # a degenerate face
            return None
        xi -= step
        if np.abs(step).max() < 1e-14 and np.abs(xi).max() < 1e3:
            return xi
    return None


def feet(xyz, points, labels, faces_b, outside, kind="node", candidates=16):
    """The normal projection of each point onto b's faces (from faces_on): per point the face's
    index and its shape functions at the foot and their derivatives (f, N, dNa, dNb). A point
    farther than `outside` face sizes from every face is an error listing every such point
    (by its label; `kind` names them)."""
    faces = [np.array(q) for q, _ in faces_b]
    size = np.sqrt(np.linalg.norm(np.array([v for _, v in faces_b]), axis=1))
    centres = np.array([xyz[q - 1].mean(axis=0) for q in faces])
    _, near = cKDTree(centres).query(points, k=min(candidates, len(faces)))
    out, missed = [], []
    for p, label, candidates_of_p in zip(points, labels, near):
        best = None
        for f in np.atleast_1d(candidates_of_p):
            X = xyz[faces[f] - 1]
            xi = project(X, p)
            if xi is None:
                continue
            N, dNa, dNb = shape(len(X), *clamp(len(X), xi))
            dist = np.linalg.norm(p - N @ X)       # to the foot, or to the nearest boundary point outside the face
            if best is None or dist < best[0]:
                best = (dist, f, N, dNa, dNb)
        if best is None or best[0] > outside * size[best[1]]:
            missed.append((label, best[0] / size[best[1]] if best else math.inf))
            continue
        out.append(best[1:])
    if missed:
        raise ValueError(f"{len(missed)} {kind}(s) of body a lie on no face of body b (farther than --outside "
                         f"{outside:g} face sizes from every face): " +
                         ", ".join(f"{n} ({o:.3g} face sizes)" for n, o in missed))
    return out


def b_side(xyz, faces_b, foot, slots):
    """The slots of b's face at a foot (f, N, dNa, dNb) of `feet`, padded to `slots`, and the
    normal from a toward b there (b's face's inward normal)."""
    f, N, dNa, dNb = foot
    q = faces_b[f][0]
    X = xyz[np.array(q) - 1]
    m = np.cross(dNa @ X, dNb @ X)
    n = -m / np.linalg.norm(m) * np.sign(m @ faces_b[f][1])
    return [x for pair in zip(map(int, q), N) for x in pair] + [0, 0.0] * (slots - len(q)), n


def slots(faces, body="b"):
    """The most nodes of the faces (from faces_on) of `body`: a CSV side's slot count."""
    if not faces:
        raise ValueError(f"no element face has all its nodes in body {body}'s node set")
    return max(len(q) for q, _ in faces)


def surface_pairs(xyz, faces_a, faces_b, outside=0.05, axis=(0.0, 0.0, 1.0), origin=(0.0, 0.0, 0.0),
                  direction=None):
    """Node-to-surface rows (node_a, [(node_b_i, w_i)] * K, area, n, t), K the most nodes of
    b's faces (a smaller face's unused slots are node 0, weight 0); faces from faces_on."""
    area = a_areas(xyz, faces_a)
    nodes = sorted(area)
    rows = []
    k = slots(faces_b)
    for na, foot in zip(nodes, feet(xyz, xyz[np.array(nodes) - 1], nodes, faces_b, outside)):
        weights, n = b_side(xyz, faces_b, foot, k)
        rows.append((int(na), *weights, area[na], *n, *sliding(xyz[na - 1], n, axis, origin, direction, na)))
    return rows


# The contact points of a face of body a in segment_pairs: Gauss's 2 x 2 on quadrilaterals
# (of 4 or 8 nodes), the 3 points of Strang and Fix (exact to degree 2) on triangles.
CONTACT_RULES = {4: GAUSS2, 8: GAUSS2, **dict.fromkeys((3, 6), [(1 / 6, 1 / 6, 1 / 6), (2 / 3, 1 / 6, 1 / 6),
                                                               (1 / 6, 2 / 3, 1 / 6)])}


def segment_pairs(xyz, faces_a, faces_b, outside=0.05, axis=(0.0, 0.0, 1.0), origin=(0.0, 0.0, 0.0),
                  direction=None):
    """Surface-to-surface rows ([(node_a_j, wa_j)] * J, [(node_b_i, w_i)] * K, area, n, t): one
    per quadrature point of a's faces (CONTACT_RULES), a's face's nodes with their shape
    functions there, the area its quadrature weight times the surface's Jacobian, and b's
    face at the point's normal projection with its shape functions at the foot. The contact
    stress is then the law of the gap at each point, and its nodal forces are consistent on
    both sides (on a quadratic face the corners take their negative shares, where nodal pairs
    must pull)."""
    points, labels, sides = [], [], []
    j, k = slots(faces_a, "a"), slots(faces_b)
    for q, _ in faces_a:
        X = xyz[np.array(q) - 1]
        for k, (xi, eta, w) in enumerate(CONTACT_RULES[len(q)]):
            N, dNa, dNb = shape(len(q), xi, eta)
            points.append(N @ X)
            labels.append(f"face {'-'.join(map(str, q))} point {k + 1}")
            pad = [0, 0.0] * (j - len(q))
            sides.append(([x for pair in zip(map(int, q), N) for x in pair] + pad,
                          w * np.linalg.norm(np.cross(dNa @ X, dNb @ X))))
    rows = []
    projected = feet(xyz, np.array(points), labels, faces_b, outside, "quadrature point")
    for p, label, (a_slots, area), foot in zip(points, labels, sides, projected):
        weights, n = b_side(xyz, faces_b, foot, k)
        rows.append((*a_slots, *weights, area, *n, *sliding(p, n, axis, origin, direction, label)))
    return rows


def segment_header(slots_a, slots_b):
    """The surface-to-surface header of `slots_a` nodes of a's faces and `slots_b` of b's."""
    return (",".join(f"node_a{k},wa{k}" for k in range(1, slots_a + 1)) + "," +
            ",".join(f"node_b{k},wb{k}" for k in range(1, slots_b + 1)) + ",area,nx,ny,nz,tx,ty,tz\n")


def write_csv(path, rows, slots_a=0):
    """The CSV of pairs or surface_pairs rows (slots_a 0: the header by the row's length), or
    of segment_pairs rows (slots_a: the slots of a's faces)."""
    if slots_a:
        header = segment_header(slots_a, (len(rows[0]) - 7 - 2 * slots_a) // 2)
    elif not rows or len(rows[0]) == 9:
        header = CSV_HEADER
    else:
        header = surface_header((len(rows[0]) - 8) // 2)
    with open(path, "w") as f:
        f.write(header)
        for r in rows:
            f.write(",".join("%d" % x if isinstance(x, int) else "%.16e" % x for x in r) + "\n")


def read_csv(path):
    """A contact-pair CSV of any of the three headers, as arrays over its P rows: (a's nodes
    (P x J), their weights, b's nodes (P x K), their weights, area, n (P x 3), t (P x 3)); a
    single node is one slot of weight 1, an unused slot node 0 of weight 0."""
    with open(path) as f:
        header = f.readline().strip().split(",")
    c = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2, comments="#")

    def side(name, weight):
        cols = [k for k, h in enumerate(header) if h.startswith("node_" + name)]
        nodes = c[:, cols].astype(int)
        w = c[:, [k + 1 for k in cols]] if header[cols[0] + 1].startswith(weight) else np.ones(nodes.shape)
        return nodes, w

    return (*side("a", "wa"), *side("b", "w"), c[:, -7], c[:, -6:-3], c[:, -3:])


def read_inp(path):
    """(xyz indexed by node id - 1, {NSET name: node ids}, [solids: node-id tuples]) of a deck:
    the element types of SOLIDS (an element's nodes may continue on the next lines); other
    element types are skipped."""
    nodes, nsets, solids, where = {}, {}, [], []
    block, name, generate, count, record = None, None, False, 0, []
    with open(path) as f:
        for lineno, raw in enumerate(f, 1):
            line = raw.strip()
            if not line or line.startswith("**"):
                continue
            if line.startswith("*"):
                if record:
                    raise ValueError(f"{path}:{where[-1]}: the element {record[0]} has {len(record) - 1} of its {count} nodes")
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
                    count = ELEMENT_NODES.get(opts.get("TYPE", "").upper(), 0)
                    block = "solid" if count else "other"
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
                elif block == "solid":
                    if not record:
                        where.append(lineno)
                    record += [int(x) for x in fields]
                    if len(record) > count + 1:
                        raise ValueError(f"the element {record[0]} has more than its {count} nodes")
                    if len(record) == count + 1:
                        solids.append(tuple(record[1:]))
                        record = []
            except ValueError as e:
                raise ValueError(f"{path}:{lineno}: {e}") from None
    if record:
        raise ValueError(f"{path}:{where[-1]}: the element {record[0]} has {len(record) - 1} of its {count} nodes")
    if not nodes:
        raise ValueError(f"{path}: no *NODE block")
    for e, lineno in zip(solids, where):
        missing = [k for k in e if k not in nodes]
        if missing:
            raise ValueError(f"{path}:{lineno}: the element names node {missing[0]}, which no *NODE line defines")
    n = max(nodes)
    xyz = np.full((n, 3), np.nan)
    for k, v in nodes.items():
        xyz[k - 1] = v
    return xyz, nsets, solids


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
    ap.add_argument("--segment", action="store_true",
                    help="a pair per quadrature point of a's faces, each a point of a face of b (surface to "
                         "surface: consistent on quadratic faces; the meshes need not match)")
    ap.add_argument("--outside", type=float, default=0.05,
                    help="with --surface or --segment: how far a point of a may lie from the nearest face of b "
                         "(outside it, or off its surface), in face sizes (default 0.05)")
    a = ap.parse_args()
    try:
        xyz, nsets, solids = read_inp(a.deck)
        for s in (a.a, a.b):
            if s.upper() not in nsets:
                raise ValueError(f"{a.deck}: no *NSET named {s} (sets: {', '.join(sorted(nsets)) or 'none'})")
        faces_a = faces_on(xyz, solids, nsets[a.a.upper()])
        if a.surface and a.segment:
            raise ValueError("--surface and --segment are two kinds of pairs: give one")
        if a.segment:
            rows = segment_pairs(xyz, faces_a, faces_on(xyz, solids, nsets[a.b.upper()]), a.outside, a.axis, a.origin,
                                 a.direction)
        elif a.surface:
            rows = surface_pairs(xyz, faces_a, faces_on(xyz, solids, nsets[a.b.upper()]), a.outside, a.axis, a.origin,
                                 a.direction)
        else:
            rows = pairs(xyz, faces_a, nsets[a.b.upper()], a.tolerance, a.axis, a.origin, a.direction)
    except (OSError, ValueError) as e:
        sys.exit(f"contact_pairs.py: {e}")
    write_csv(a.out, rows, slots(faces_a, "a") if a.segment else 0)
    print(f"{len(rows)} pairs, total area {sum(r[-7] for r in rows):.6g} m^2 -> {a.out}")


if __name__ == "__main__":
    main()
