"""Off-screen pyvista rendering of H5MD runs to MP4, GIF or PNG frames.

    warpsph render RUN.h5 [--out movie.mp4|movie.gif|frames/] [--color velocity] [--size 1280x720]
                   [--fps 10] [--frames 0:50] [--camera xy|xz|yz|iso]

Works without a display or GPU: when no ``DISPLAY`` is set, VTK is pointed at EGL (Debian
package libegl1) or OSMesa (libosmesa6), whichever is installed. Solid particles are drawn grey,
fluid particles coloured by the chosen field with a colour bar in its unit; every frame shows the
simulated time; 2D runs are drawn flat, seen from +z.
"""

import ctypes.util
import json
import os
import re

import h5py
import numpy as np

from warpsph.io import reason

COLOURS = {  # --color -> (H5MD field, bar title)
    "velocity": ("velocity", "|v| [m/s]"),
    "density": ("density", "density [kg/m^d]"),
    "pressure": ("pressure", "pressure [Pa]"),
    "concentration": ("concentration", "C (mass fraction)"),
    "phase": ("species", "phase id"),
}
CAMERAS = ("xy", "xz", "yz", "iso")


class RenderError(ValueError):
    """A render request that cannot be met: the message says what and why."""


def ensure_offscreen():
    """Choose VTK's off-screen OpenGL when there is no display (EGL, else OSMesa)."""
    if os.environ.get("DISPLAY") or os.environ.get("VTK_DEFAULT_OPENGL_WINDOW"):
        return
    if ctypes.util.find_library("EGL"):
        os.environ["VTK_DEFAULT_OPENGL_WINDOW"] = "vtkEGLRenderWindow"
    elif ctypes.util.find_library("OSMesa"):
        os.environ["VTK_DEFAULT_OPENGL_WINDOW"] = "vtkOSOpenGLRenderWindow"
    else:
        raise RenderError("no display and no off-screen OpenGL library: install the Debian package libegl1 "
                          "(EGL) or libosmesa6 (OSMesa)")


def open_run(path: str):
    """The run's h5py file, checked to be H5MD written by warpsph, every object of it opened and
    every attribute read (``whole``)."""
    if not os.path.exists(path):
        raise RenderError(f"{path}: no such file")
    try:
        f = h5py.File(path, "r")
    except OSError:
        raise RenderError(f"{path}: not an HDF5 file") from None
    try:
        whole(f)
        if "h5md" not in f or "particles/all/position/value" not in f:
            raise RenderError(f"{path}: not an H5MD particle file (no /h5md or /particles/all/position)")
        if "parameters" not in f:
            raise RenderError(f"{path}: an H5MD file, but not a warpsph run's (no /parameters)")
    except RenderError:
        f.close()
        raise
    return f


def whole(f: h5py.File):
    """A RenderError naming the file and the object where an object of ``f`` cannot be opened or
    an attribute read (a corrupt file)."""
    def walk(group):
        for name in read(group, list):
            try:
                item = group[name]
                dict(item.attrs)
            except (OSError, KeyError, ValueError, RuntimeError) as exc:
                raise RenderError(f"{f.filename}: cannot read {group.name.rstrip('/')}/{name}: {reason(exc)}") from None
            if isinstance(item, h5py.Group):
                walk(item)

    walk(f)


def read(node, index=slice(None)):
    """``node[index]`` (a dataset's values), or ``index(node)``; a RenderError naming the file and
    the node where the file cannot give it."""
    try:
        return index(node) if callable(index) else node[index]
    except (OSError, KeyError, ValueError, RuntimeError) as exc:
        raise RenderError(f"{node.file.filename}: cannot read {node.name}: {reason(exc)}") from None


def beside(path: str) -> str:
    """The movie RUN.mp4 beside the run's file RUN.h5 (or RUN.h5.part)."""
    return re.sub(r"\.h5(\.part)?$", "", path) + ".mp4"


def frame_range(spec: str | None, count: int) -> range:
    """Frames 'a:b' (Python slice bounds) of ``count``; all when None."""
    if spec is None:
        return range(count)
    try:
        a, _, b = spec.partition(":")
        start = int(a) if a else 0
        stop = int(b) if b else count
    except ValueError:
        raise RenderError(f"--frames {spec!r}: expected START:STOP (integers)") from None
    if not (0 <= start < stop <= count):
        raise RenderError(f"--frames {spec!r} is outside the run: it has frames 0 to {count - 1}")
    return range(start, stop)


def render(path: str, out: str, *, color: str = "velocity", size=(1280, 720), fps: int = 10, frames: str | None = None,
           camera: str | None = None, point_size: float | None = None) -> list:
    """Render the frames of run ``path`` to ``out`` (.mp4, .gif, or a folder of PNGs); returns the
    files written."""
    if color not in COLOURS:
        raise RenderError(f"--color {color!r} is not a field; allowed: {', '.join(COLOURS)}")
    if camera is not None and camera not in CAMERAS:
        raise RenderError(f"--camera {camera!r}; allowed: {', '.join(CAMERAS)}")
    f = open_run(path)
    try:
        return _render(f, out, color, size, fps, frames, camera, point_size)
    finally:
        f.close()


def _render(f, out, color, size, fps, frames, camera, point_size) -> list:
    field, title = COLOURS[color]
    g = f["particles/all"]
    if f"{field}/value" not in g:
        raise RenderError(f"--color {color!r}: the run stores no {field}")
    solid = np.asarray(json.loads(f["parameters"].attrs.get("phase_solid", "[0]")))
    dim = int(g["box"].attrs["dimension"])
    times = read(g["position/time"])
    todo = frame_range(frames, len(times))
    ensure_offscreen()
    import pyvista as pv

    x_all = g["position/value"]
    species = read(g["species/value"], todo[0]) if "species/value" in g else np.zeros(x_all.shape[1], dtype=np.int32)
    is_solid = solid[np.clip(species, 0, len(solid) - 1)] != 0  # a run that stores no species: all fluid

    def points(k):
        x = read(x_all, k)
        return np.column_stack([x, np.zeros(len(x))]) if dim == 2 else x

    def values(k):
        v = read(g[f"{field}/value"], k)
        return np.linalg.norm(v, axis=1) if v.ndim == 2 else v.astype(np.float64)

    scalars = np.concatenate([values(k)[~is_solid] for k in todo])
    clim = (float(scalars.min()), float(scalars.max()) if scalars.max() > scalars.min() else float(scalars.min()) + 1.0)
    p0 = points(todo[0])
    n_fluid = int((~is_solid).sum())
    point_size = point_size or float(np.clip(0.9 * min(size) / max(np.sqrt(n_fluid) if dim == 2 else n_fluid ** (1 / 3), 1) / 1.5, 1, 12))
    plotter = pv.Plotter(off_screen=True, window_size=list(size))
    plotter.set_background("white")
    fluid = pv.PolyData(p0[~is_solid])
    fluid[title] = values(todo[0])[~is_solid]
    plotter.add_mesh(fluid, scalars=title, clim=clim, cmap="viridis", point_size=point_size,
                     render_points_as_spheres=False, scalar_bar_args={"title": title, "color": "black", "vertical": True, "position_x": 0.86,
                                      "position_y": 0.15, "height": 0.7, "fmt": "%.3g"})
    wall = None
    if is_solid.any():
        wall = pv.PolyData(p0[is_solid])
        plotter.add_mesh(wall, color="grey", point_size=point_size, render_points_as_spheres=False)
    label = plotter.add_text("", position="upper_left", font_size=12, color="black")
    view = camera or ("xy" if dim == 2 else "iso")
    {"xy": plotter.view_xy, "xz": plotter.view_xz, "yz": plotter.view_yz, "iso": plotter.view_isometric}[view]()
    if dim == 2:
        plotter.enable_parallel_projection()
    plotter.reset_camera()
    written = []
    movie = out.endswith((".mp4", ".gif"))
    partial = "{}.part{}".format(*os.path.splitext(out))  # the movie until its last frame: never half a movie at out
    os.makedirs(os.path.dirname(os.path.abspath(out)) if movie else out, exist_ok=True)
    if movie:
        try:
            plotter.open_movie(partial, framerate=fps) if out.endswith(".mp4") else plotter.open_gif(partial, fps=fps)
        except (ImportError, ModuleNotFoundError) as exc:
            raise RenderError(f"writing {out} needs imageio and imageio-ffmpeg: {exc}") from None
        written.append(out)
    scenario = f["parameters"].attrs.get("scenario", "")
    done = False
    try:
        for k in todo:
            fluid.points = points(k)[~is_solid]
            fluid[title] = values(k)[~is_solid]
            if wall is not None:
                wall.points = points(k)[is_solid]
            label.SetText(2, f"{scenario}  t = {times[k]:.4g} s")
            if movie:
                plotter.write_frame()  # renders the scene itself
            else:
                plotter.render()  # before every screenshot: a stale frame otherwise
                name = os.path.join(out, f"frame_{k:05d}.png")
                plotter.screenshot(name)
                written.append(name)
        done = True
    finally:
        plotter.close()  # and the movie's writer
        if movie and os.path.exists(partial):
            os.replace(partial, out) if done else os.remove(partial)
    return written
