"""Write the procedural OBJ meshes of the asset models (trimesh).

The meshes are generated rather than drawn so that the repository holds the recipe, not just
the output: change a number here, run ``python assets/tools/make_meshes.py`` and commit the
OBJ files it writes into ``assets/<model>/meshes/``. Each model has one function returning
``{mesh_name: trimesh.Trimesh}`` registered in ``MODELS``; ``main()`` writes them all (or the
models named on the command line). Output is deterministic, so a rerun gives an empty diff.

Primitive builders (``superellipsoid``, ``loft``) produce closed, outward-facing meshes so
MuJoCo can compute their volume without complaint.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import trimesh

ASSETS_DIR = Path(__file__).resolve().parent.parent


def _spow(x: np.ndarray, p: float) -> np.ndarray:
    """Signed power, the building block of superquadrics."""
    return np.sign(x) * np.abs(x) ** p


def _closed_mesh(vertices: np.ndarray, faces: np.ndarray) -> trimesh.Trimesh:
    mesh = trimesh.Trimesh(vertices=vertices, faces=faces, process=True)
    trimesh.repair.fix_normals(mesh)
    if not mesh.is_watertight or mesh.volume <= 0:
        raise RuntimeError("generated mesh is not a closed, outward-facing surface")
    return mesh


def _rings_to_mesh(rings: list[np.ndarray], bottom: np.ndarray, top: np.ndarray) -> trimesh.Trimesh:
    """Stitch rings of equal vertex count (bottom to top) and close both ends with a pole."""
    n = len(rings[0])
    verts = [bottom[None, :], *rings, top[None, :]]
    vertices = np.concatenate(verts, axis=0)
    faces: list[tuple[int, int, int]] = []
    first, last = 1, 1 + (len(rings) - 1) * n
    top_idx = len(vertices) - 1
    for j in range(n):
        k = (j + 1) % n
        faces.append((0, first + k, first + j))
        faces.append((top_idx, last + j, last + k))
    for i in range(len(rings) - 1):
        a, b = 1 + i * n, 1 + (i + 1) * n
        for j in range(n):
            k = (j + 1) % n
            faces.append((a + j, a + k, b + k))
            faces.append((a + j, b + k, b + j))
    return _closed_mesh(vertices, np.asarray(faces))


def superellipsoid(
    radii: Sequence[float],
    exponents: tuple[float, float] = (0.6, 0.6),
    segments: int = 32,
    rings: int = 16,
    flat_front_x: float | None = None,
) -> trimesh.Trimesh:
    """A superellipsoid centred at the origin; exponents < 1 make it boxier.

    ``flat_front_x`` clips the +x side to a plane, which gives the flat face region of a head.
    """
    a, b, c = radii
    e_lat, e_lon = exponents
    u = np.linspace(-math.pi, math.pi, segments, endpoint=False)
    v = np.linspace(-math.pi / 2, math.pi / 2, rings + 1)[1:-1]
    ring_list = []
    for vi in v:
        cv, sv = _spow(np.cos(vi), e_lat), _spow(np.sin(vi), e_lat)
        x = a * cv * _spow(np.cos(u), e_lon)
        y = b * cv * _spow(np.sin(u), e_lon)
        z = np.full_like(u, c * sv)
        ring = np.stack([x, y, z], axis=1)
        if flat_front_x is not None:
            ring[:, 0] = np.minimum(ring[:, 0], flat_front_x)
        ring_list.append(ring)
    return _rings_to_mesh(ring_list, np.array([0.0, 0.0, -c]), np.array([0.0, 0.0, c]))


def loft(
    profile: Sequence[tuple[float, float, float]],
    exponent: float = 0.8,
    segments: int = 32,
) -> trimesh.Trimesh:
    """A solid of superellipse cross-sections along z: ``profile`` is (z, half_x, half_y) rows.

    The ends are closed flat at the first and last z; a dome is made by ending the profile
    with shrinking sections.
    """
    u = np.linspace(-math.pi, math.pi, segments, endpoint=False)
    cu, su = _spow(np.cos(u), exponent), _spow(np.sin(u), exponent)
    ring_list = [np.stack([rx * cu, ry * su, np.full_like(u, z)], axis=1) for z, rx, ry in profile]
    z0, z1 = profile[0][0], profile[-1][0]
    return _rings_to_mesh(ring_list, np.array([0.0, 0.0, z0]), np.array([0.0, 0.0, z1]))


def _dome(z0: float, height: float, rx: float, ry: float, steps: int) -> list[tuple[float, ...]]:
    """Elliptic shoulder rows from (z0, rx, ry) rising ``height`` to a small top."""
    rows = []
    for i in range(1, steps + 1):
        t = (i / (steps + 1)) * (math.pi / 2)
        rows.append((z0 + height * math.sin(t), rx * math.cos(t), ry * math.cos(t)))
    return rows


def _along_x(mesh: trimesh.Trimesh, start: float) -> trimesh.Trimesh:
    """Turn a z-axis mesh so its axis is +x, starting at x = ``start``."""
    rot = trimesh.transformations.rotation_matrix(math.pi / 2, [0.0, 1.0, 0.0])
    mesh = mesh.copy()
    mesh.apply_transform(rot)
    mesh.apply_translation([start - mesh.bounds[0][0], 0.0, 0.0])
    return mesh


def _limb(length: float, half_thin: float, half_wide: float, segments: int = 16) -> trimesh.Trimesh:
    """A flattened rounded paddle along +x from 0 to ``length`` (thin in y, wide in z)."""
    rows: list[tuple[float, float, float]] = []
    cap = 5
    for i in range(cap + 1):  # rounded ends with an elliptic profile
        t = (i + 1) / (cap + 1) * (math.pi / 2)
        rows.append(
            (half_wide * (1 - math.cos(t)), half_wide * math.sin(t), half_thin * math.sin(t))
        )
    taper = 0.9
    for i in reversed(range(cap + 1)):
        t = (i + 1) / (cap + 1) * (math.pi / 2)
        rows.append(
            (
                length - half_wide * taper * (1 - math.cos(t)),
                half_wide * taper * math.sin(t),
                half_thin * taper * math.sin(t),
            )
        )
    body = loft([(z, rz, ry) for z, rz, ry in rows], exponent=0.9, segments=segments)
    # loft's x is the wide half (becomes -z after the turn), y the thin half.
    return _along_x(body, 0.0)


# ---------------------------------------------------------------- models


def sota_meshes() -> dict[str, trimesh.Trimesh]:
    """The Sota-like robot: head shell, face plate, torso, base, upper and lower arm.

    Dimensions follow assets/sota/README.md: the head joints sit 0.195 m above the base, the
    head spans 0.09 m above them, the torso tapers from 0.05 m half-width at the bottom to
    0.03 m at the neck so the arms (shoulders at y = +-0.039) hang clear of it.
    """
    head = superellipsoid((0.05, 0.06, 0.045), (0.55, 0.5), 32, 18, flat_front_x=0.042)
    head.apply_translation([0.0, 0.0, 0.045])
    face = superellipsoid((0.0015, 0.046, 0.034), (0.35, 0.35), 24, 10)
    torso_rows = [
        (0.0, 0.044, 0.048),
        (0.04, 0.042, 0.046),
        (0.09, 0.037, 0.040),
        (0.13, 0.032, 0.034),
        *_dome(0.13, 0.035, 0.032, 0.034, 5),
        (0.166, 0.004, 0.004),
    ]
    torso = loft(torso_rows, exponent=0.8, segments=32)
    neck = loft([(0.150, 0.016, 0.016), (0.192, 0.014, 0.014)], exponent=1.0, segments=20)
    base_rows = [(0.0, 0.043, 0.047), (0.004, 0.045, 0.049), (0.005, 0.044, 0.048)]
    base = loft(base_rows, exponent=0.8, segments=32)
    return {
        "head": head,
        "face": face,
        "torso": torso,
        "neck": neck,
        "base": base,
        "upper_arm": _limb(0.050, 0.009, 0.012),
        "lower_arm": _limb(0.058, 0.008, 0.012),
    }


#: One entry per asset folder; other models add their builder here.
MODELS: dict[str, Callable[[], dict[str, trimesh.Trimesh]]] = {
    "sota": sota_meshes,
}


def write_meshes(
    model: str, meshes: dict[str, trimesh.Trimesh], root: Path = ASSETS_DIR
) -> list[Path]:
    """Write ``meshes`` as ``root/<model>/meshes/<name>.obj``; returns the paths written."""
    out_dir = root / model / "meshes"
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, mesh in sorted(meshes.items()):
        path = out_dir / f"{name}.obj"
        text = trimesh.exchange.obj.export_obj(
            mesh, include_normals=False, include_texture=False, include_color=False, digits=6
        )
        lines = [line for line in text.splitlines() if not line.startswith("#")]
        path.write_text(
            f"# {model}/{name}: generated by assets/tools/make_meshes.py\n"
            + "\n".join(lines)
            + "\n"
        )
        paths.append(path)
    return paths


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "models", nargs="*", help=f"models to write (default: all of {sorted(MODELS)})"
    )
    args = parser.parse_args(argv)
    unknown = set(args.models) - set(MODELS)
    if unknown:
        parser.error(f"unknown model(s): {sorted(unknown)}")
    for model in args.models or sorted(MODELS):
        meshes = MODELS[model]()
        for path in write_meshes(model, meshes):
            mesh = meshes[path.stem]
            print(f"{path.relative_to(ASSETS_DIR)}: {len(mesh.faces)} faces")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
