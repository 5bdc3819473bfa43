"""Triangle meshes of the computational window with the intruder cut out.

:func:`build_mesh` runs gmsh on the window rectangle minus the intruder
(``outline * R + corner``) with a graded mesh-size field and writes MSH 4.1
with the physical groups ``inlet`` (top edge), ``outlet`` (bottom edge),
``walls`` (left and right edges), ``intruder`` (the hole's boundary) and the
surface ``domain``.  Meshes are cached by a hash of everything that determines
them (see :func:`mesh_geometry`).  :func:`load_mesh` reads a mesh into
scikit-fem and validates it; :func:`mesh_quality` reports element quality and
the meshed hole against the exact geometry.

Notes
-----
Mesh-size field (lengths in metres, ``f`` the resolution factor of
:data:`~kinetic_flow.scene.RESOLUTIONS`):

.. math:: h(\\mathbf x) = \\min\\bigl(h_f + (h_c - h_f)\\,\\min(1, d_I/G),\\;
          h_f + (h_c - h_f)\\,\\min(1, d_B/G)\\bigr)

with ``h_f = mesh.size_intruder * R * f``, ``h_c = mesh.size_far * R * f``,
``G = mesh.grading * R``, ``d_I`` the distance to the intruder outline and
``d_B`` the distance to the *band*: the box from the intruder's bottom to
``mesh.band * R`` above its top, widened on both sides by
``BAND_SIDE * mesh.band * R`` (the shock's legs).  gmsh evaluates it with
Distance/Threshold/Box/Min fields; :func:`target_size` is the same function
in numpy, used for the quality checks.

The outline is sampled by arc length with spacing ``h_f`` (the geometry's
``outline(spacing)``) and each outline segment is one mesh edge, so the hole
is exactly that polygon: no clusters of tiny edges at corners or curve ends.

Environment
-----------
``KINETIC_FLOW_MESH_DIR``
    Folder of the mesh cache (default: ``./meshes`` in the working directory).
"""
from .build import build_mesh, cached_mesh_path, mesh_dir, mesh_in
from .check import load_mesh, mesh_quality
from .sizing import (BAND_SIDE, BOUNDARIES, DOMAIN, GMSH_OPTIONS, MESH_FORMAT_VERSION, MeshGeometry,
                     mesh_geometry, target_size)

__all__ = [
    "MESH_FORMAT_VERSION", "BOUNDARIES", "DOMAIN", "BAND_SIDE", "GMSH_OPTIONS", "MeshGeometry",
    "mesh_geometry", "target_size", "mesh_dir", "cached_mesh_path", "mesh_in", "build_mesh", "load_mesh",
    "mesh_quality",
]
