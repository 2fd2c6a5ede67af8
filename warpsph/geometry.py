"""Solids as signed distance functions, and the lattice of particles that fills them (host side).

A shape is a solid region given by its signed distance phi(x) [m] to its surface: phi > 0 outside
(in the fluid), phi <= 0 inside. Shapes combine (``a | b``: the union; ``a - b``: a without b) and
repeat (``Periodic``); ``Grains`` is a pack of discs or spheres from centres and radii, and
``ImageSolid`` a solid drawn as a binary image. A ``Body`` is a named shape with a prescribed
velocity. ``fill`` puts particles on a cell-centred lattice of spacing dx: fluid where every body
has phi > 0, solid where -r_c < phi <= 0 (r_c the kernel support), each solid particle with its
body's outward normal (grad phi) and its depth -phi. The domain's periodic axes repeat every body.
"""

from dataclasses import dataclass
from typing import Callable
import itertools
import math

import numpy as np

from warpsph.params import ParameterError


def lattice(counts, spacing: float, origin) -> np.ndarray:
    """Cell-centred lattice points origin + (k + 1/2) spacing, k < counts per axis; shape (N, 3)."""
    axes = [origin[a] + (np.arange(counts[a]) + 0.5) * spacing for a in range(len(counts))]
    grids = np.meshgrid(*axes, indexing="ij")
    pts = np.zeros((grids[0].size, 3))
    for a, g in enumerate(grids):
        pts[:, a] = g.ravel()
    return pts


HEXAGONAL = 2 / math.sqrt(3)  # the ratio of a hexagonal lattice's spacing along its rows to that between them


def rings(centre, r_in: float, r_out: float, spacing: float, ratio: float = 1.0) -> np.ndarray:
    """Concentric rings about ``centre`` in the z = centre_z plane, at radii r_in + (k + 1/2) spacing
    below r_out, each of round(2 pi r / (ratio spacing)) evenly spaced points, alternate rings turned
    by half a point; shape (N, 3) [m], ratio spacing^2 of area per point. The lattice of flows between
    coaxial cylinders: a ring slides along itself, as the rows of the cell-centred lattice slide in a
    plane channel. At ``ratio`` = HEXAGONAL the spacings along and between the rings are a hexagonal
    lattice's (nearer isotropic in its fourth moments than a square one, on which the central viscous
    form's shear viscosity depends)."""
    pts = []
    for k, r in enumerate(np.arange(r_in + 0.5 * spacing, r_out, spacing)):
        count = max(int(round(2 * math.pi * r / (ratio * spacing))), 1)
        angle = (np.arange(count) + 0.5 * (k % 2)) * 2 * math.pi / count
        pts.append(np.stack([r * np.cos(angle), r * np.sin(angle), np.zeros(count)], axis=1))
    return np.concatenate(pts) + np.asarray(centre, dtype=float)


class Shape:
    """A solid region: ``distance(x)`` is phi at points x (N, 3) [m], > 0 outside."""

    def distance(self, x: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def normal(self, x: np.ndarray, eps: float) -> np.ndarray:
        """Unit outward normals grad phi at x (N, 3), by central differences of step eps [m]."""
        grad = np.stack([(self.distance(x + e) - self.distance(x - e)) / (2 * eps) for e in eps * np.eye(3)], axis=1)
        return grad / np.maximum(np.linalg.norm(grad, axis=1, keepdims=True), 1e-300)

    def __or__(self, other):
        return Union((self, other))

    def __sub__(self, other):
        return Difference(self, other)


@dataclass(frozen=True)
class HalfSpace(Shape):
    """The solid behind a plane through ``point`` [m], ``outward`` its normal into the fluid."""

    point: tuple
    outward: tuple

    def distance(self, x):
        n = np.asarray(self.outward, dtype=float)
        return (x - np.asarray(self.point, dtype=float)) @ (n / np.linalg.norm(n))


@dataclass(frozen=True)
class Box(Shape):
    """An axis-aligned solid box [lo, hi] [m] (in 2D give z from -inf to inf, or any range holding 0)."""

    lo: tuple
    hi: tuple

    def distance(self, x):
        lo, hi = np.asarray(self.lo, dtype=float), np.asarray(self.hi, dtype=float)
        q = np.maximum(lo - x, x - hi)  # > 0 outside along an axis
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
        return np.where(np.all(q <= 0, axis=1), np.max(q, axis=1), outside)


@dataclass(frozen=True)
class Ball(Shape):
    """A solid disc (2D: points have z = 0) or sphere of ``radius`` [m] about ``centre``."""

    centre: tuple
    radius: float

    def distance(self, x):
        return np.linalg.norm(x - np.asarray(self.centre, dtype=float), axis=1) - self.radius


@dataclass(frozen=True)
class Cylinder(Shape):
    """A solid circular cylinder of ``radius`` [m] about the line through ``centre`` along ``axis``
    (0, 1, 2), infinite along it."""

    centre: tuple
    radius: float
    axis: int = 2

    def distance(self, x):
        d = x - np.asarray(self.centre, dtype=float)
        d[:, self.axis] = 0.0
        return np.linalg.norm(d, axis=1) - self.radius


@dataclass(frozen=True)
class Union(Shape):
    shapes: tuple

    def distance(self, x):
        return np.min([s.distance(x) for s in self.shapes], axis=0)


@dataclass(frozen=True)
class Difference(Shape):
    """The solid ``a`` without the region of ``b``."""

    a: Shape
    b: Shape

    def distance(self, x):
        return np.maximum(self.a.distance(x), -self.b.distance(x))


@dataclass(frozen=True)
class Periodic(Shape):
    """``shape`` (lying in one cell [origin, origin + period)) repeated along the axes of nonzero
    ``period`` [m]."""

    shape: Shape
    period: tuple
    origin: tuple = (0.0, 0.0, 0.0)

    def distance(self, x):
        period, origin = np.asarray(self.period, dtype=float), np.asarray(self.origin, dtype=float)
        axes = np.nonzero(period > 0)[0]
        folded = x.copy()
        folded[:, axes] -= np.floor((x[:, axes] - origin[axes]) / period[axes]) * period[axes]
        return np.min([self.shape.distance(folded + shift) for shift in image_shifts(period)], axis=0)


@dataclass(frozen=True)
class Grains(Shape):
    """A pack of solid discs (2D, z = 0) or spheres: ``centres`` (N, 3) [m], ``radii`` (N,) [m]."""

    centres: np.ndarray
    radii: np.ndarray

    def distance(self, x):
        centres, radii = np.asarray(self.centres, dtype=float), np.asarray(self.radii, dtype=float)
        out = np.empty(len(x))
        step = max(1, 2 ** 22 // max(len(radii), 1))  # points per chunk: ~4M point-grain distances
        for k in range(0, len(x), step):
            d = np.linalg.norm(x[k:k + step, None, :] - centres[None], axis=2) - radii[None]
            out[k:k + step] = d.min(axis=1)
        return out


IMAGE_SMOOTHING = 2.0  # Gaussian smoothing of a binary image [pixels] before its surface is found
MIN_PIXELS_PER_DX = 4  # pixels per particle spacing an image needs


class ImageSolid(Shape):
    """A solid drawn as a binary image covering the box [lo, hi] [m]: ``image[ix, iy(, iz)]``
    nonzero where solid (x first; ``read_image`` turns a PNG, whose rows run down, this way round).

    Its surface is the 1/2 level of the image smoothed by a Gaussian of IMAGE_SMOOTHING pixels,
    found to a fraction of a pixel by linear interpolation between pixel centres along each axis;
    phi(x) is the distance from x to the tangent plane of the nearest such surface point, and the
    normal that point's (on a disc of 80 pixels radius: phi within 0.035 px on average and 0.11 px
    rms of the exact distance, normals within 2.2 degrees rms). ``periodic``: per axis."""

    def __init__(self, image: np.ndarray, lo, hi, periodic):
        from scipy import ndimage
        from scipy.spatial import cKDTree

        image = np.asarray(image)
        values = np.unique(image)
        if image.ndim not in (2, 3) or len(values) > 2:
            raise ParameterError(f"image: a binary image (two values) of 2 or 3 axes is needed; got shape "
                                 f"{image.shape} with {len(values)} values ({values[:5]}...)")
        dim = image.ndim
        self.lo = np.asarray(lo, dtype=float)[:dim]
        self.length = np.asarray(hi, dtype=float)[:dim] - self.lo
        self.pixel = self.length / np.asarray(image.shape)
        if not np.allclose(self.pixel, self.pixel[0], rtol=1e-6):
            raise ParameterError(f"image: {image.shape} pixels do not match the domain {tuple(self.length)} m: the "
                                 f"pixel sizes {tuple(self.pixel)} m differ between the axes")
        self.periodic = tuple(bool(p) for p in periodic[:dim])
        modes = ["wrap" if p else "nearest" for p in self.periodic]
        s = ndimage.gaussian_filter((image != 0).astype(float), IMAGE_SMOOTHING, mode=modes) - 0.5  # > 0 in the solid
        grad = np.stack([np.gradient(s, axis=b) if not self.periodic[b] else
                         0.5 * (np.roll(s, -1, axis=b) - np.roll(s, 1, axis=b)) for b in range(dim)], axis=-1)
        points, normals = [], []
        for a in range(dim):
            nxt = np.roll(s, -1, axis=a)
            cross = np.sign(s) != np.sign(nxt)
            if not self.periodic[a]:
                cross[(slice(None),) * a + (-1,)] = False
            idx = np.nonzero(cross)
            t = s[idx] / (s[idx] - nxt[idx])
            at = np.stack(idx, axis=1).astype(float) + 0.5
            at[:, a] += t
            points.append(at)
            nb = list(idx)
            nb[a] = (nb[a] + 1) % s.shape[a]
            normals.append(-((1 - t)[:, None] * grad[idx] + t[:, None] * grad[tuple(nb)]))
        if sum(len(p) for p in points) == 0:
            raise ParameterError("image: it has no surface (every pixel is solid, or none is)")
        self.points = np.concatenate(points) % np.asarray(s.shape)  # [pixels]
        n = np.concatenate(normals)
        self.normals = n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
        box = np.where(self.periodic, np.asarray(s.shape, dtype=float), 1e9)
        self.tree = cKDTree(self.points, boxsize=box)
        self.dim = dim
        self.pixels_per_m = 1.0 / self.pixel[0]

    def _nearest(self, x):
        p = (x[:, :self.dim] - self.lo) * self.pixels_per_m
        size = self.length * self.pixels_per_m
        p = np.where(self.periodic, np.mod(p, size), p)
        _, k = self.tree.query(p)
        d = p - self.points[k]
        d = np.where(self.periodic, d - np.round(d / size) * size, d)
        return d, k

    def distance(self, x):
        d, k = self._nearest(x)
        return np.sum(d * self.normals[k], axis=1) / self.pixels_per_m

    def normal(self, x, eps):
        _, k = self._nearest(x)
        out = np.zeros((len(x), 3))
        out[:, :self.dim] = self.normals[k]
        return out


def read_image(path: str) -> np.ndarray:
    """A binary image from a PNG (rows run down; returned x first, y up) or a numpy file (.npy,
    used as stored: [ix, iy(, iz)])."""
    if path.endswith(".npy"):
        return np.load(path, allow_pickle=False)
    import imageio.v3 as iio

    img = np.asarray(iio.imread(path))
    if img.ndim == 3:  # colour channels: binary means every channel agrees
        img = img[..., :3].max(axis=2) if img.shape[2] >= 3 else img[..., 0]
    return img[::-1].T


def solid_from_image(image, domain, dx: float, dim: int) -> ImageSolid:
    """The solid of a binary ``image`` (an array, or a path for ``read_image``) covering ``domain``
    (warpsph.domain.Domain) for particles of spacing dx [m]: an error unless it has ``dim`` axes
    and at least MIN_PIXELS_PER_DX pixels per dx."""
    image = read_image(image) if isinstance(image, str) else np.asarray(image)
    if image.ndim != dim:
        raise ParameterError(f"image: it has {image.ndim} axes (shape {image.shape}); a {dim}D domain needs {dim}")
    solid = ImageSolid(image, domain.lo, domain.hi, domain.periodic)
    if dx / solid.pixel[0] < MIN_PIXELS_PER_DX * (1 - 1e-9):
        raise ParameterError(f"image: {dx / solid.pixel[0]:.3g} pixels per particle spacing dx = {dx:g} m; at least "
                             f"{MIN_PIXELS_PER_DX} are needed (a finer image, or a larger dx)")
    return solid


@dataclass(frozen=True)
class Body:
    """A named solid: its ``shape``; its ``velocity`` [m/s], with which its particles move
    (translation only); the velocity of its surface relative to it, with which the fluid is dragged
    while its particles stay in place: ``slide`` [m/s], a velocity whose tangential part (at each
    solid particle's foot point on the surface) is the surface's (a belt, a lid), and ``spin``
    [rad/s], an angular velocity about the axis through ``centre`` [m] (a cylinder or a sphere
    turning about its axis: the surface of a body of revolution moves along itself, so its
    particles need not move; ``fill`` refuses another shape); each of velocity, slide and spin is
    constant (a 3-tuple) or a function of time t [s] returning one. ``slip``: the Navier slip length
    l [m], 0 for no slip, inf for free slip (warpsph.terms.navier_slip)."""

    name: str
    shape: Shape
    velocity: tuple | Callable = (0.0, 0.0, 0.0)
    slip: float = 0.0
    slide: tuple | Callable = (0.0, 0.0, 0.0)
    spin: tuple | Callable = (0.0, 0.0, 0.0)
    centre: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        if not (self.slip >= 0):
            raise ParameterError(f"body {self.name!r}: slip length {self.slip!r} m is not allowed: must be >= 0 "
                                 "(0: no slip, inf: free slip)")
        for what in ("velocity", "slide", "spin"):
            self.vector_at(what, 0.0)
        spins = callable(self.spin) or self.spin_at(0.0).any()
        if spins and (self.translates_in_time() or self.velocity_at(0.0).any()):
            raise ParameterError(f"body {self.name!r}: a spinning body stays in place (its centre is fixed); got "
                                 f"velocity {self.velocity!r}, allowed: (0, 0, 0)")

    def moves_in_time(self) -> bool:
        """Its velocity, slide or spin is a function of time."""
        return any(callable(getattr(self, what)) for what in ("velocity", "slide", "spin"))

    def translates_in_time(self) -> bool:
        """Its velocity is a function of time (its particles accelerate)."""
        return callable(self.velocity)

    def sliding(self) -> bool:
        """Its surface moves relative to its particles (a slide or a spin)."""
        return any(callable(getattr(self, w)) or np.any(self.vector_at(w, 0.0)) for w in ("slide", "spin"))

    def vector_at(self, what: str, t: float) -> np.ndarray:
        """Its ``what`` (velocity, slide or spin) at t [s]."""
        value = getattr(self, what)
        v = np.asarray(value(t) if callable(value) else value, dtype=float).reshape(-1)
        if v.shape != (3,) or not np.all(np.isfinite(v)):
            unit = "rad/s" if what == "spin" else "m/s"
            raise ParameterError(f"body {self.name!r}: its {what} at t = {t:.6g} s is {v.tolist()}; allowed: "
                                 f"three finite numbers [{unit}]")
        return v

    def velocity_at(self, t: float) -> np.ndarray:
        return self.vector_at("velocity", t)

    def spin_at(self, t: float) -> np.ndarray:
        return self.vector_at("spin", t)


def image_shifts(period) -> list:
    """The shifts -1, 0, +1 periods along each axis of nonzero ``period``, as (3,) vectors."""
    period = np.asarray(period, dtype=float)
    axes = [a for a in range(3) if period[a] > 0]
    shifts = []
    for k in itertools.product((-1, 0, 1), repeat=len(axes)):
        s = np.zeros(3)
        s[axes] = np.asarray(k) * period[axes]
        shifts.append(s)
    return shifts


@dataclass
class Filling:
    """Particles of a domain filled by ``fill``: positions x (N, 3) [m], ``body`` (-1 for fluid,
    else the body's index), and for solid particles their outward ``normal`` and ``depth`` [m];
    the porosity the fluid particles represent (N_fluid dx^d / V) and the geometric one."""

    x: np.ndarray
    body: np.ndarray
    normal: np.ndarray
    depth: np.ndarray
    porosity: float
    geometric_porosity: float
    # where some body has a slip length (else zero), solid particles' first principal direction of the
    # surface at their foot point x + depth normal, and the principal curvatures (N, 2) [1/m], > 0 convex
    tangent: np.ndarray
    curvature: np.ndarray

    @property
    def fluid(self) -> np.ndarray:
        return self.body < 0


def fill(bodies, domain, dx: float, dim: int, support: float, samples: int = 4, points=None) -> Filling:
    """Fluid and solid particles of ``bodies`` (Body) on the cell-centred lattice of spacing dx [m]
    over ``domain`` (warpsph.domain.Domain, whose sides are whole multiples of dx), or at the given
    candidate ``points`` (N, 3) [m] of that spacing (``rings``), with support radius r_c =
    ``support`` [m]. The geometric porosity is sampled at ``samples``^d points per lattice cell. Errors: a side not a multiple of dx, no fluid, fluid within r_c of a non-periodic
    face of the domain (the solid there is cut), and a solid thinner than r_c (fluid that sees one
    of its particles from behind the particle's surface)."""
    lo, hi = np.asarray(domain.lo, dtype=float), np.asarray(domain.hi, dtype=float)
    counts = np.round((hi - lo)[:dim] / dx).astype(int)
    if not np.allclose(counts * dx, (hi - lo)[:dim], rtol=1e-9, atol=1e-12 * dx):
        raise ParameterError(f"domain: its sides {tuple((hi - lo)[:dim])} m are not whole multiples of dx = {dx:g} m")
    period = np.where(np.asarray(domain.periodic[:3]), hi - lo, 0.0)
    period[dim:] = 0.0
    shifts = image_shifts(period)

    def distances(x):  # (bodies, N): phi of each body, with the domain's periodic images
        return np.stack([np.min([b.shape.distance(x + s) for s in shifts], axis=0) for b in bodies]) if bodies else \
            np.full((0, len(x)), np.inf)

    x = lattice(counts, dx, lo) if points is None else np.asarray(points, dtype=float)
    phi = distances(x)
    nearest = np.argmin(phi, axis=0) if bodies else np.zeros(len(x), dtype=int)
    phi_min = phi[nearest, np.arange(len(x))] if bodies else np.full(len(x), np.inf)
    fluid = phi_min > 0
    solid = ~fluid & (phi_min > -support)
    if not fluid.any():
        raise ParameterError(f"geometry: the bodies {[b.name for b in bodies]} leave no fluid in the domain")
    for a in range(dim):
        if not domain.periodic[a]:
            near = fluid & ((x[:, a] - lo[a] < support) | (hi[a] - x[:, a] < support))
            if near.any():
                raise ParameterError(f"geometry: fluid lies within the kernel support r_c = {support:g} m of the domain's "
                                     f"non-periodic {'xyz'[a]} faces (at {x[near][0, :dim].tolist()} m): a solid there "
                                     "must fill at least r_c inside the domain")
    keep = fluid | solid
    x, body = x[keep], np.where(fluid, -1, nearest)[keep]
    normal, depth, tangent, curvature = np.zeros_like(x), np.zeros(len(x)), np.zeros_like(x), np.zeros((len(x), 2))
    slip = any(b.slip > 0 for b in bodies)  # Navier walls need the surfaces' curvature (every body's, then)
    for k, b in enumerate(bodies):
        mine = body == k
        if mine.any():
            depth[mine] = -phi[k, keep][mine]
            normal[mine] = outward_normal(b.shape, x[mine], shifts, dx)
            if dim == 2:
                normal[mine, 2] = 0.0
            if slip:
                tangent[mine], curvature[mine] = surface_curvature(
                    b.shape, x[mine] + depth[mine, None] * normal[mine], normal[mine], shifts, dx, dim)
    check_thickness(x, body, normal, bodies, period, support, lambda k, pts: outward_normal(bodies[k].shape, pts, shifts, dx))
    for k, b in enumerate(bodies):
        check_revolution(b, x[body == k] + depth[body == k, None] * normal[body == k], normal[body == k])
    # geometric porosity: cells whose centre is nearer the surface than half their diagonal, sampled
    cells = lattice(counts, dx, lo)
    phi_cells = phi_min if points is None else np.min(distances(cells), axis=0, initial=np.inf)
    cut = np.abs(phi_cells) < 0.5 * math.sqrt(dim) * dx
    sub = lattice([samples] * dim, dx / samples, np.zeros(3)) - np.r_[np.full(dim, 0.5 * dx), np.zeros(3 - dim)]
    cut_fluid = np.mean([np.min(distances(cells[cut] + s), axis=0) > 0 for s in sub], axis=0) if cut.any() else 0.0
    sampled = (np.sum((phi_cells > 0) & ~cut) + np.sum(cut_fluid)) / len(cells)
    volume = float(np.prod((hi - lo)[:dim]))
    return Filling(x=x, body=body, normal=normal, depth=depth, porosity=float(fluid.sum() * dx ** dim / volume),
                   geometric_porosity=float(sampled), tangent=tangent, curvature=curvature)


def check_revolution(body: Body, foot: np.ndarray, normal: np.ndarray, t: float = 0.0):
    """A spinning body's surface moves along itself: spin x (foot - centre) has no normal part
    beyond 1% of its largest size at any solid particle's foot point (a body of revolution about
    the spin's axis), else a ParameterError."""
    spin = body.spin_at(t)
    if not spin.any() or len(foot) == 0:
        return
    u = np.cross(spin, foot - np.asarray(body.centre, dtype=float))
    across = np.abs(np.sum(u * normal, axis=1))
    worst = int(np.argmax(across))
    if across[worst] > 0.01 * np.max(np.linalg.norm(u, axis=1)):
        raise ParameterError(f"body {body.name!r}: spinning at {spin.tolist()} rad/s about {list(body.centre)} m, its "
                             f"surface would move across itself (at {foot[worst].round(9).tolist()} m, "
                             f"{across[worst]:.3g} m/s along the normal): only a body of revolution about that axis "
                             "may spin in place")


def outward_normal(shape, pts, shifts, dx: float) -> np.ndarray:
    """``shape``'s outward normals at ``pts``, each from the periodic image (``shifts``) nearest it."""
    best = np.argmin([shape.distance(pts + s) for s in shifts], axis=0)
    return shape.normal(pts + np.asarray(shifts)[best], 1e-3 * dx)


def surface_curvature(shape, pts, normal, shifts, dx: float, dim: int) -> tuple:
    """(t1 (N, 3), kappa (N, 2) [1/m]): the first principal direction and the principal curvatures
    of ``shape``'s surface at the points ``pts`` on it (unit outward ``normal``), the eigen-pairs of
    the shape operator grad n in the tangent plane, grad n by central differences of the normal
    over dx / 2; kappa > 0 where the solid is convex (a disc of radius a: 1 / a). In 2D t1 is the
    in-plane tangent and kappa_2 = 0."""
    eps = 0.5 * dx
    grad = np.zeros((len(pts), 3, 3))  # grad[:, a, b] = d n_a / d x_b
    for b in range(dim):
        e = eps * np.eye(3)[b]
        grad[:, :, b] = (outward_normal(shape, pts + e, shifts, dx) - outward_normal(shape, pts - e, shifts, dx)) / (2 * eps)
    project = np.eye(3) - normal[:, :, None] * normal[:, None, :]
    k = project @ grad @ project
    k = 0.5 * (k + np.swapaxes(k, 1, 2))
    if dim == 2:
        t1 = np.stack([-normal[:, 1], normal[:, 0], np.zeros(len(pts))], axis=1)
        return t1, np.stack([np.einsum("na,nab,nb->n", t1, k, t1), np.zeros(len(pts))], axis=1)
    top = 1e3 / dx  # above every curvature: the normal's eigenvalue comes last
    values, vectors = np.linalg.eigh(k + top * normal[:, :, None] * normal[:, None, :])
    return vectors[:, :, 0], values[:, :2]


def check_thickness(x, body, normal, bodies, period, support: float, normal_of):
    """A solid too thin for its particles: a fluid particle i within r_c of a solid particle j of
    body k lies behind j, (x_i - x_j) . n_j < 0, and faces away from it: the normal of k's surface
    nearest i, ``normal_of(k, x_i)``, makes more than 90 degrees with n_j (i sees the far side's
    surface). Where fluid lies on both sides, a solid must be 2 r_c thick."""
    fluid, solid = np.nonzero(body < 0)[0], np.nonzero(body >= 0)[0]
    if not len(solid):
        return
    fi, sj = pairs_within(x[fluid], x[solid], support, period)
    i, j = fluid[fi], solid[sj]
    d = x[i] - x[j]
    d -= np.where(period > 0, np.round(d / np.where(period > 0, period, 1.0)) * period, 0.0)
    behind = np.nonzero(np.sum(d * normal[j], axis=1) < 0.0)[0]
    facing = np.zeros(len(behind))
    for k in np.unique(body[j[behind]]):
        of_k = body[j[behind]] == k
        facing[of_k] = np.sum(normal_of(k, x[i[behind][of_k]]) * normal[j[behind][of_k]], axis=1)
    behind = behind[facing < 0.0]
    if len(behind):
        i, j = i[behind[0]], j[behind[0]]
        raise ParameterError(f"geometry: body {bodies[body[j]].name!r} is thinner than the kernel support allows "
                             f"(r_c = {support:g} m; with fluid on both sides it must be 2 r_c thick): the fluid at "
                             f"{np.round(x[i], 12).tolist()} m lies behind its solid particle at "
                             f"{np.round(x[j], 12).tolist()} m")


def pairs_within(a: np.ndarray, b: np.ndarray, radius: float, period) -> tuple:
    """(i, j): the pairs of points a[i], b[j] closer than ``radius`` [m] (minimum images along the
    axes of nonzero ``period``), by binning b into cells of side ``radius``."""
    period = np.asarray(period, dtype=float)
    lo = np.minimum(a.min(axis=0), b.min(axis=0))
    shape = np.maximum(np.ceil((np.maximum(a.max(axis=0), b.max(axis=0)) - lo) / radius).astype(int) + 1, 1)
    wrap = (period > 0) & (np.floor(period / radius) >= 3)
    shape = np.where(wrap, np.floor(period / radius).astype(int), shape)
    size = np.where(wrap, period / np.maximum(shape, 1), radius)

    def cells(p):
        c = np.floor((p - lo) / size).astype(int)
        return np.where(wrap, np.mod(c, shape), np.clip(c, 0, shape - 1))

    cb = cells(b)
    key = np.ravel_multi_index(cb.T, shape)
    order = np.argsort(key, kind="stable")
    starts = np.searchsorted(key[order], np.arange(np.prod(shape)))
    counts = np.diff(np.r_[starts, len(b)])
    ca = cells(a)
    out_i, out_j = [], []
    for offset in itertools.product(*[(-1, 0, 1) if n > 1 else (0,) for n in shape]):
        c = ca + np.asarray(offset)
        inside = np.all(wrap | ((c >= 0) & (c < shape)), axis=1)
        c = np.where(wrap, np.mod(c, shape), np.clip(c, 0, shape - 1))
        k = np.ravel_multi_index(c.T, shape)
        n = np.where(inside, counts[k], 0)
        for m in range(int(n.max()) if len(n) else 0):
            has = np.nonzero(n > m)[0]
            j = order[starts[k[has]] + m]
            d = a[has] - b[j]
            d -= np.where(period > 0, np.round(d / np.where(period > 0, period, 1.0)) * period, 0.0)
            close = np.sum(d * d, axis=1) < radius * radius
            out_i.append(has[close])
            out_j.append(j[close])
    if not out_i:
        return np.zeros(0, dtype=int), np.zeros(0, dtype=int)
    i, j = np.concatenate(out_i), np.concatenate(out_j)
    unique = np.unique(i * len(b) + j)  # a periodic axis of three or fewer cells can meet a pair twice
    return unique // len(b), unique % len(b)
