"""Keyword arguments shared by the closure tests (grain density and diameter of the default scene)."""
RHO_P, D = 2500.0, 3e-3


def kw(e, d=True):
    """The closures' keyword arguments at restitution ``e`` (with the diameter unless ``d`` is False)."""
    out = dict(rho_p=RHO_P, restitution=e)
    if d:
        out["d"] = D
    return out
