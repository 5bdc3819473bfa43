"""Running gmsh and the mesh cache."""
from __future__ import annotations

import contextlib
import logging
import os
import threading
import time
from pathlib import Path

from ..io import atomic_path
from ..scene import Scene
from .check import load_mesh
from .sizing import DOMAIN, GMSH_OPTIONS, MeshGeometry, mesh_geometry

__all__ = ["mesh_dir", "cached_mesh_path", "build_mesh"]

log = logging.getLogger(__name__)

_GMSH_LOCK = threading.RLock()


def mesh_dir() -> Path:
    """The mesh cache folder: ``$KINETIC_FLOW_MESH_DIR`` or ``./meshes``."""
    env = os.environ.get("KINETIC_FLOW_MESH_DIR")
    return Path(env) if env else Path.cwd() / "meshes"


def cached_mesh_path(scene: Scene) -> Path:
    """Where :func:`build_mesh` caches the mesh of ``scene``."""
    return _cache_path(mesh_geometry(scene))


def _cache_path(geom: MeshGeometry) -> Path:
    return mesh_dir() / f"{geom.label}-{geom.digest[:16]}.msh"


@contextlib.contextmanager
def _gmsh_session(options: dict[str, float]):
    """An empty gmsh model with ``options`` set.

    Initialises and finalises gmsh unless the caller already did; then the
    caller's option values are restored and its models are left alone.
    gmsh messages go to this module's logger.
    """
    import gmsh

    with _GMSH_LOCK:
        own = not gmsh.isInitialized()
        if own:
            # interruptible=False: do not replace the process's SIGINT handler
            gmsh.initialize(readConfigFiles=False, interruptible=False)
        options = {"General.Terminal": 0, **options}
        saved = {} if own else {k: gmsh.option.getNumber(k) for k in options}
        try:
            for name, value in options.items():
                gmsh.option.setNumber(name, value)
            gmsh.logger.start()
            gmsh.model.add(f"kinetic_flow_{os.getpid()}_{threading.get_ident()}")
            try:
                yield gmsh
            except Exception as exc:  # gmsh raises bare Exceptions
                raise RuntimeError(f"gmsh failed: {exc}") from exc
            finally:
                for msg in gmsh.logger.get():
                    level = logging.WARNING if msg.startswith(("Warning", "Error")) else logging.DEBUG
                    log.log(level, "gmsh: %s", msg)
                gmsh.logger.stop()
                gmsh.model.remove()
        finally:
            for name, value in saved.items():
                gmsh.option.setNumber(name, value)
            if own:
                gmsh.finalize()


def _write_gmsh(geom: MeshGeometry, path: Path) -> None:
    """Mesh ``geom`` with gmsh and write MSH 4.1 to ``path``."""
    x0, x1, y0, y1 = geom.box
    with _gmsh_session({**GMSH_OPTIONS, "Mesh.MeshSizeMax": geom.h_far}) as gmsh:
        geo = gmsh.model.geo
        corners = [geo.addPoint(x, y, 0.0) for x, y in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))]
        bottom, right, top, left = (geo.addLine(corners[i], corners[(i + 1) % 4]) for i in range(4))
        outer = geo.addCurveLoop([bottom, right, top, left])
        hole_pts = [geo.addPoint(float(x), float(y), 0.0) for x, y in geom.outline]
        hole = [geo.addLine(hole_pts[i], hole_pts[(i + 1) % len(hole_pts)]) for i in range(len(hole_pts))]
        surface = geo.addPlaneSurface([outer, geo.addCurveLoop(hole)])
        geo.synchronize()
        for c in hole:  # one mesh edge per outline segment: the hole is exactly the outline
            gmsh.model.mesh.setTransfiniteCurve(c, 2)
        for name, curves in (("inlet", [top]), ("outlet", [bottom]), ("walls", [left, right]),
                             ("intruder", hole)):
            gmsh.model.addPhysicalGroup(1, curves, name=name)
        gmsh.model.addPhysicalGroup(2, [surface], name=DOMAIN)

        field = gmsh.model.mesh.field
        dist = field.add("Distance")
        field.setNumbers(dist, "CurvesList", hole)
        field.setNumber(dist, "Sampling", 6)
        thr = field.add("Threshold")
        field.setNumber(thr, "InField", dist)
        for key, val in (("SizeMin", geom.h_fine), ("SizeMax", geom.h_far),
                         ("DistMin", 0.0), ("DistMax", geom.grading)):
            field.setNumber(thr, key, val)
        fields = [thr]
        if geom.band is not None:
            box = field.add("Box")
            bx0, bx1, by0, by1 = geom.band
            for key, val in (("VIn", geom.h_fine), ("VOut", geom.h_far), ("XMin", bx0), ("XMax", bx1),
                             ("YMin", by0), ("YMax", by1), ("ZMin", -1.0), ("ZMax", 1.0),
                             ("Thickness", geom.grading)):
                field.setNumber(box, key, val)
            fields.append(box)
        fmin = field.add("Min")
        field.setNumbers(fmin, "FieldsList", fields)
        field.setAsBackgroundMesh(fmin)

        gmsh.model.mesh.generate(2)
        gmsh.write(str(path))


def mesh_in(scene: Scene, folder: str | Path | None) -> Path:
    """The mesh of ``scene`` in ``folder``, built there once under its cache file name
    (:func:`cached_mesh_path`); without a folder, the cache's."""
    if not folder:
        return build_mesh(scene)
    path = Path(folder) / cached_mesh_path(scene).name
    return path if path.is_file() else build_mesh(scene, path)


def build_mesh(scene: Scene, path: str | Path | None = None, *, force: bool = False) -> Path:
    """Build (or reuse) the mesh of ``scene`` and return its path.

    Parameters
    ----------
    scene : Scene
        The scene; only its mesh-determining fields matter (:func:`mesh_geometry`).
    path : path-like, optional
        Where to write the mesh.  Default: the cache file :func:`cached_mesh_path`,
        reused if it exists.  An explicit path is always (re)written, copied
        from the cache when the cache has the mesh.
    force : bool
        Rebuild even if the cache file exists.

    Returns
    -------
    Path
        The MSH 4.1 file.

    Notes
    -----
    The file is written to a temporary name in the destination folder,
    validated with :func:`load_mesh` and renamed into place, so concurrent
    builders (threads or processes) never see a partial file; the last rename
    wins and all of them write the same mesh.
    """
    geom = mesh_geometry(scene)
    cache = _cache_path(geom)
    dest = Path(path) if path is not None else cache
    if path is None and cache.is_file() and not force:
        log.info("reusing mesh %s", cache)
        return cache
    if path is not None and cache.is_file() and not force and dest.resolve() != cache.resolve():
        with atomic_path(dest) as tmp:
            tmp.write_bytes(cache.read_bytes())
        log.info("copied cached mesh %s to %s", cache, dest)
        return dest
    with _GMSH_LOCK:  # threads of one process: build once
        if path is None and cache.is_file() and not force:
            return cache
        start = time.perf_counter()
        with atomic_path(dest, suffix=".msh") as tmp:
            _write_gmsh(geom, tmp)
            mesh = load_mesh(tmp)
        log.info("built mesh %s: %d nodes, %d elements in %.2f s", dest, mesh.nvertices,
                 mesh.nelements, time.perf_counter() - start)
    return dest

