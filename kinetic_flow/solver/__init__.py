"""Granular hydrodynamics on continuous P1 elements (invariant-domain preserving).

Layers: :mod:`operators` (c_ij, lumped mass, normals) → :mod:`thermo` (EOS from
closures) → :mod:`riemann` (guaranteed wave-speed bound) → :mod:`hyperbolic`
(IDP update) → :mod:`boundary`, :mod:`sources`, :mod:`parabolic` →
:mod:`simulation` (time stepping) → :mod:`steady` (run to the stopping rule) →
:mod:`sequencing` (start from coarser meshes' steady states, via :mod:`transfer`).
"""
