"""Structured polar triangle mesh of a spring, with a sliding band in the air gap.

Nodes sit on concentric circles ("rings") at ``n_theta`` angles each; every quadrilateral
cell between two rings is split into two first-order triangles (alternating diagonals).
Every circle of the geometry (ring, back-iron and magnet radii) is a node ring, and every
angular magnet edge is a node line: the nearest node of the uniform angular grid is moved
onto the edge (in its whole ring) and the move is blended out across the air-gap layers, so
edges are meshed exactly, never snapped.

The rotor nodes and the stator nodes form two meshes that touch on the two circles of the
sliding band, the middle layer of the air gap, where both have the uniform angular grid.
Rotating the rotor by ``k`` angular cells (``k * 2 pi / n_theta`` rad) only reconnects the
band triangles to rotor nodes shifted by ``k``: no remeshing, no interpolation. Angles
that are not a whole number of cells raise ``ValueError``. Coordinates are in m, in the
frame of the ring that holds the node (the band and the stator are in the global frame).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.checks import check_instance, check_integer, check_number
from .geometry import TWO_PI, Part, SpringGeometry

AIR, IRON, MAGNET = 0, 1, 2  # region codes of the triangles
ROTOR, STATOR, BAND = 0, 1, 2  # side codes of the triangles


@dataclass(frozen=True)
class MeshSpec:
    """Mesh density: ``n_theta`` angular cells on the circle; radial size ``h_r`` (m) next to
    the air gap, growing by ``grading`` (m per m) with the distance from the gap; ``n_gap``
    radial layers across the air gap (>= 3; the middle one is the sliding band)."""

    n_theta: int = 360
    h_r: float = 0.5e-3
    grading: float = 0.1
    n_gap: int = 4

    def __post_init__(self) -> None:
        for name, low, high in (("n_theta", 12, 10**5), ("n_gap", 3, 1000)):
            check_integer(name, getattr(self, name), low=low, high=high)
        check_number("h_r (m)", self.h_r)
        check_number("grading (m per m)", self.grading, allow_zero=True)

    def refined(self, factor: int) -> MeshSpec:
        """The spec with every cell split ``factor`` times in both directions."""
        return MeshSpec(self.n_theta * factor, self.h_r / factor, self.grading / factor,
                        self.n_gap * factor)


@dataclass(frozen=True)
class PolarMesh:
    """A meshed spring. Ring ``i`` has radius ``radii[i]`` (m) and node angles ``theta[i]``
    (rad, own frame); node ``i * n_theta + j`` is node ``j`` of ring ``i``. Rings
    ``0..n_rotor_rings-1`` belong to the rotor, the rest to the stator; layer ``l`` (the
    triangles between rings ``l`` and ``l+1``) with ``l = n_rotor_rings - 1`` is the band.
    Triangle arrays: ``tri`` (node ids at rotation 0), ``layer``, ``side`` (ROTOR, STATOR,
    BAND), ``region`` (AIR, IRON, MAGNET), ``magnet`` (index into
    ``geometry.magnets()``, -1 if none). ``gap_rings`` are the ring ids of ``rotor.r_out``
    and ``stator.r_in``."""

    geometry: SpringGeometry
    spec: MeshSpec
    radii: np.ndarray
    theta: np.ndarray
    n_rotor_rings: int
    xy: np.ndarray
    tri: np.ndarray
    layer: np.ndarray
    side: np.ndarray
    region: np.ndarray
    magnet: np.ndarray
    gap_rings: tuple[int, int]

    @property
    def n_theta(self) -> int:
        """Angular cells on the circle."""
        return self.spec.n_theta

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return self.xy.shape[0]

    @property
    def cell_angle(self) -> float:
        """The angular cell ``2 pi / n_theta`` (rad): the rotor turns in steps of it."""
        return TWO_PI / self.n_theta

    @property
    def band_layer(self) -> int:
        """Layer id of the sliding band."""
        return self.n_rotor_rings - 1

    def gap_layers(self) -> np.ndarray:
        """Layer ids of the air gap (from ``rotor.r_out`` to ``stator.r_in``)."""
        return np.arange(self.gap_rings[0], self.gap_rings[1])

    def dirichlet_nodes(self) -> np.ndarray:
        """Nodes on the inner and outer boundary circles (``A_z = 0``)."""
        n = self.n_theta
        last = self.radii.size - 1
        return np.concatenate([np.arange(n), last * n + np.arange(n)])


def rotation_steps(mesh: PolarMesh, angle: float) -> int:
    """The rotor angle ``angle`` (rad) as a whole number of angular cells.

    Raises ``ValueError`` if ``angle`` is not a multiple of ``2 pi / n_theta`` (to 1e-9 of
    a cell): the sliding band represents only those angles exactly.
    """
    steps = float(angle) / mesh.cell_angle
    k = round(steps)
    if not np.isfinite(steps) or abs(steps - k) > 1e-9 * max(1.0, abs(steps)):
        raise ValueError(
            f"rotor angle {float(angle)!r} rad is not a multiple of the mesh's angular cell "
            f"2 pi/{mesh.n_theta} = {mesh.cell_angle!r} rad; choose angles on that grid "
            f"or another n_theta"
        )
    return int(k) % mesh.n_theta


def triangles(mesh: PolarMesh, k: int) -> np.ndarray:
    """Triangle node ids with the rotor turned by ``k`` cells: the band's rotor nodes shift."""
    tri = mesh.tri.copy()
    n = mesh.n_theta
    band = mesh.side == BAND
    ring = mesh.n_rotor_rings - 1
    t = tri[band]
    inner = t < (ring + 1) * n
    t[inner] = ring * n + np.mod(t[inner] - ring * n - k, n)
    tri[band] = t
    return tri


def global_xy(mesh: PolarMesh, k: int) -> np.ndarray:
    """Node coordinates (m) in the global frame with the rotor turned by ``k`` cells."""
    xy = mesh.xy.copy()
    nr = mesh.n_rotor_rings * mesh.n_theta
    a = k * mesh.cell_angle
    c, s = np.cos(a), np.sin(a)
    x, y = xy[:nr, 0].copy(), xy[:nr, 1].copy()
    xy[:nr, 0] = c * x - s * y
    xy[:nr, 1] = s * x + c * y
    return xy


def _subdivide(bps: np.ndarray, dist: np.ndarray, spec: MeshSpec) -> list[float]:
    """Node radii splitting each interval of ``bps`` into cells of about
    ``h_r + grading * dist`` (``dist``: distance of the interval from the gap, m)."""
    out = [float(bps[0])]
    for a, b, d in zip(bps[:-1], bps[1:], dist, strict=True):
        n = max(1, int(np.ceil((b - a) / (spec.h_r + spec.grading * d) - 1e-9)))
        out.extend(np.linspace(a, b, n + 1)[1:].tolist())
    return out


def _angular_offsets(part: Part, n: int) -> np.ndarray:
    """Per-node angular moves (rad) that put the part's magnet edges on node lines."""
    d = TWO_PI / n
    delta = np.zeros(n)
    taken = np.full(n, np.nan)
    # Edges shared by touching magnets appear once per magnet, as floating-point copies
    # that may round to neighbouring node lines: merge copies equal modulo 2 pi first.
    edges = np.sort(part.edge_angles())
    if edges.size:
        keep = np.append(True, np.diff(edges) > 1e-9)
        if edges.size > 1 and TWO_PI - edges[-1] + edges[0] <= 1e-9:
            keep[-1] = False
        edges = edges[keep]
    for e in edges:
        j = int(np.round(e / d)) % n
        move = np.mod(e - j * d + np.pi, TWO_PI) - np.pi
        if not np.isnan(taken[j]):
            if abs(np.mod(taken[j] - e + np.pi, TWO_PI) - np.pi) > 1e-12:
                raise ValueError(
                    f"two magnet edges ({taken[j]:.6f} and {e:.6f} rad) fall in one angular "
                    f"cell of 2 pi/{n} rad; raise n_theta"
                )
            continue
        taken[j] = e
        delta[j] = move
    return delta


def _classify(part: Part, r_mid: float, th_mid: np.ndarray,
              mag_offset: int) -> tuple[np.ndarray, np.ndarray]:
    """Region codes and magnet ids of one layer of quads of ``part`` (centres given)."""
    region = np.full(th_mid.shape, AIR, dtype=np.int8)
    mag = np.full(th_mid.shape, -1, dtype=np.int32)
    if part.iron is not None and part.iron_r_in < r_mid < part.iron_r_out:
        region[:] = IRON
    for i, m in enumerate(part.magnets):
        if m.r_in < r_mid < m.r_out:
            inside = m.contains_angle(th_mid)
            region[inside] = MAGNET
            mag[inside] = mag_offset + i
    return region, mag


def build_mesh(geometry: SpringGeometry, spec: MeshSpec | None = None) -> PolarMesh:
    """Mesh ``geometry`` (a rotor inside a stator) with the density ``spec``.

    Raises ``ValueError`` if two magnet edges fall into one angular cell.
    """
    check_instance("geometry", geometry, SpringGeometry)
    if spec is not None:
        check_instance("spec", spec, MeshSpec)
    return mesh_geometry(geometry, spec if spec is not None else MeshSpec())


def mesh_geometry(geometry: SpringGeometry, spec: MeshSpec) -> PolarMesh:
    """:func:`.build_mesh` of a validated ``geometry`` and ``spec`` (the package's own call,
    e.g. the design loop's): the same mesh, without the argument checks."""
    n = spec.n_theta
    rot, sta = geometry.rotor, geometry.stator
    g1, g2 = geometry.gap
    # radial rings
    bp = rot.breakpoints()
    r_rot = _subdivide(bp, g1 - bp[1:], spec)
    bp = sta.breakpoints()
    r_sta = _subdivide(bp, bp[:-1] - g2, spec)
    gap = np.linspace(g1, g2, spec.n_gap + 1)
    n_side = (spec.n_gap - 1) // 2  # rotor-side gap layers; the band is layer n_side
    rotor_r = r_rot + gap[1:n_side + 1].tolist()
    stator_r = gap[n_side + 1:-1].tolist() + r_sta
    radii = np.asarray(rotor_r + stator_r)
    n_rr = len(rotor_r)
    n_part_rot = len(r_rot)  # rings of the rotor body (the last one at g1)
    # angular positions: uniform grid plus edge moves, blended out across the gap
    base = np.arange(n) * (TWO_PI / n)
    w = np.ones(radii.size)
    w[n_part_rot - 1:n_rr] = np.linspace(1.0, 0.0, n_rr - n_part_rot + 1)
    first_sta_body = n_rr + len(stator_r) - len(r_sta)
    w[n_rr:first_sta_body + 1] = np.linspace(0.0, 1.0, first_sta_body - n_rr + 1)
    delta = np.zeros((radii.size, n))
    delta[:n_rr] = _angular_offsets(rot, n)
    delta[n_rr:] = _angular_offsets(sta, n)
    theta = base[None, :] + w[:, None] * delta
    xy = np.stack([(radii[:, None] * np.cos(theta)).ravel(),
                   (radii[:, None] * np.sin(theta)).ravel()], axis=1)
    # triangles, layer by layer
    n_layers = radii.size - 1
    li, jj = np.meshgrid(np.arange(n_layers), np.arange(n), indexing="ij")
    jn = (jj + 1) % n
    a, b = li * n + jj, li * n + jn
    c, d = (li + 1) * n + jn, (li + 1) * n + jj
    flip = ((li + jj) % 2).astype(bool)
    t1 = np.where(flip[..., None], np.stack([a, b, d], -1), np.stack([a, b, c], -1))
    t2 = np.where(flip[..., None], np.stack([b, c, d], -1), np.stack([a, c, d], -1))
    tri = np.stack([t1, t2], axis=2).reshape(-1, 3)[:, [0, 2, 1]]  # counter-clockwise
    layer = np.repeat(li.ravel(), 2)
    # sides, regions, magnets (classified at quad centres in the part's own frame)
    th1 = np.roll(theta[:-1], -1, axis=1)
    th1[:, -1] += TWO_PI
    th0 = theta[:-1]
    th_mid = 0.5 * (th0 + th1)
    r_mid = 0.5 * (radii[:-1] + radii[1:])
    side_l = np.where(np.arange(n_layers) < n_rr - 1, ROTOR,
                      np.where(np.arange(n_layers) == n_rr - 1, BAND, STATOR))
    region = np.full((n_layers, n), AIR, dtype=np.int8)
    mag = np.full((n_layers, n), -1, dtype=np.int32)
    n_rot_mag = len(rot.magnets)
    for ell in range(n_layers):
        rm = r_mid[ell]
        if rm < g1:
            region[ell], mag[ell] = _classify(rot, rm, th_mid[ell], 0)
        elif rm > g2:
            region[ell], mag[ell] = _classify(sta, rm, th_mid[ell], n_rot_mag)
    mesh = PolarMesh(
        geometry=geometry,
        spec=spec,
        radii=radii,
        theta=theta,
        n_rotor_rings=n_rr,
        xy=xy,
        tri=tri.astype(np.int64),
        layer=layer,
        side=np.repeat(side_l, 2 * n).astype(np.int8),
        region=np.repeat(region.ravel(), 2),
        magnet=np.repeat(mag.ravel(), 2),
        gap_rings=(n_part_rot - 1, first_sta_body),
    )
    _check_orientation(mesh)
    return mesh


def _check_orientation(mesh: PolarMesh) -> None:
    p = mesh.xy[mesh.tri]
    area2 = ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
             - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1]))
    if np.any(area2 <= 1e-9 * np.median(np.abs(area2))):
        raise ValueError(
            "mesh has inverted or degenerate triangles: magnet edges too close; raise n_theta"
        )
