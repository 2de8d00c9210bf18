"""Mean surge drift coefficients ``D(omega)`` of the preset hulls by BEM, written as a table.

Run ``python -m tlp_env.sea.drift_bem`` (needs the ``bem`` extra: ``pip install tlp-env[bem]``,
i.e. Capytaine >= 3.0) to recompute ``tlp_env/sea/data/drift_coefficients.json``; the runtime
module :mod:`tlp_env.sea.drift` reads that table with numpy only.

Method (``docs/drift.md``, "Where the coefficients come from"): Capytaine's linear
potential-flow BEM, deep water, the hull free in surge and pitch about the keel pin (RAO from
its mass matrix, the tendon's pendulum stiffness and ``TLPConfig.pitch_restoring``), an
interior lid against irregular frequencies, and the far-field formula (Maruo 1960, Newman
1967) on the Kochin function in its energy form (:func:`far_field_surge_drift`; the momentum
form is stored as a check).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..base.files import atomic_write
from .drift import TABLE_PATH, config_geometry

__all__ = [
    "DEFAULT_OMEGAS",
    "PONTOON_WIDTH",
    "TABLE_PATH",
    "bottom_mounted_cylinder_drift",
    "default_panel",
    "far_field_surge_drift",
    "hull_drift",
    "main",
    "table_entry",
]

#: Default frequency grid [rad/s]: the wave band of the presets.
DEFAULT_OMEGAS = tuple(np.round(np.arange(0.20, 2.0001, 0.05), 4))

#: Width of an ISSC pontoon [m] (the pontoon height is twice the centroid height, 10.5 m).
PONTOON_WIDTH = 7.5

#: Kochin angles: periodic trapezoidal rule, spectrally accurate for the smooth H(theta).
N_THETA = 180


def far_field_surge_drift(kochin: np.ndarray, theta: np.ndarray, omega: float,
                          wavenumber: float, depth: float, rho: float,
                          form: str = "energy") -> float:
    """Mean surge drift per unit wave amplitude squared [N/m^2] from a Kochin function.

    Parameters
    ----------
    kochin : numpy.ndarray
        Capytaine's Kochin function ``H(theta)`` [m^2/s per m of wave amplitude] of the
        total (diffracted plus radiated, motions from the RAO) source distribution, on
        ``theta``; complex, shape ``(n_theta,)``.
    theta : numpy.ndarray
        Uniform angles ``2 pi j / n_theta``, ``j = 0 .. n_theta - 1`` [rad], ``theta[0] = 0``
        is the direction of wave propagation.
    omega : float
        Wave angular frequency [rad/s].
    wavenumber : float
        Wave number ``k`` [rad/m].
    depth : float
        Water depth ``h`` [m]; ``numpy.inf`` for deep water.
    rho : float
        Water density [kg/m^3].
    form : {"energy", "momentum"}
        ``"momentum"``: the momentum flux with its incident-scattered cross term,
        ``-(2 pi rho omega / tanh kh) Re H(0) - (2 pi rho k^2 / C) int |H|^2 cos(theta)``;
        valid for any motion. ``"energy"`` (Maruo 1960): the cross term replaced by the
        energy balance of a body without losses (``Re H(0)`` from ``int |H|^2``),
        ``(2 pi rho k^2 / C) int |H|^2 (1 - cos theta)``, ``C = tanh kh + kh / cosh^2 kh``;
        positive by construction and free of the cancellation of two large terms that
        makes the momentum form inaccurate for a freely surging hull in long waves.

    Returns
    -------
    float
        ``D`` [N/m^2]: the mean surge force in regular waves of amplitude ``a`` is ``D a^2``.
    """
    kh = wavenumber * depth
    if not np.isfinite(kh) or kh > 350.0:
        tanh_kh, c = 1.0, 1.0
    else:
        tanh_kh = math.tanh(kh)
        c = tanh_kh + kh / math.cosh(kh) ** 2
    dtheta = 2.0 * math.pi / theta.size
    power = np.abs(kochin) ** 2
    quadratic = 2.0 * math.pi * rho * wavenumber**2 / c
    if form == "energy":
        return quadratic * float(np.sum(power * (1.0 - np.cos(theta))) * dtheta)
    if form == "momentum":
        return (-2.0 * math.pi * rho * omega / tanh_kh * float(np.real(kochin[0]))
                - quadratic * float(np.sum(power * np.cos(theta)) * dtheta))
    raise ValueError(f"form must be 'energy' or 'momentum', got {form!r}")


def _column_mesh(radius: float, draft: float, panel: float, *, bottom: bool):
    """Rotation-symmetric meshes of a vertical column (side, keel disk if ``bottom``) from
    ``z = -draft`` to the water line, and of its interior lid at ``z = 0``."""
    import capytaine as cpt  # optional extra: bem

    n_theta = max(8, math.ceil(2.0 * math.pi * radius / panel))
    n_z = max(2, math.ceil(draft / panel))
    n_r = max(2, math.ceil(radius / panel))
    wedge_angle = 2.0 * math.pi / n_theta
    side = cpt.mesh_vertical_cylinder(length=draft, radius=radius,
                                      center=(0.0, 0.0, -draft / 2.0),
                                      resolution=(0, 1, n_z), _theta_max=wedge_angle)
    if bottom:
        keel = cpt.mesh_disk(radius=radius, center=(0.0, 0.0, -draft), normal=(0.0, 0.0, -1.0),
                             resolution=(n_r, 1), _theta_max=wedge_angle)
        side = cpt.Mesh.join_meshes(side, keel)
    lid = cpt.mesh_disk(radius=radius, center=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0),
                        resolution=(n_r, 1), _theta_max=wedge_angle)
    return (cpt.RotationSymmetricMesh(wedge=side, n=n_theta),
            cpt.RotationSymmetricMesh(wedge=lid, n=n_theta))


def _hull_mesh(diameter: float, draft: float, pontoon_volume: float,
               pontoon_centroid: float, panel: float):
    """Column (keel at ``z = -draft``) plus, if ``pontoon_volume > 0``, the ISSC corner:
    two half pontoons of section ``2 z_P x PONTOON_WIDTH`` along -x and -y."""
    import capytaine as cpt  # optional extra: bem

    radius = diameter / 2.0
    column, lid = _column_mesh(radius, draft, panel, bottom=True)
    if pontoon_volume <= 0.0:
        return column, lid
    column, lid = column.merged(), lid.merged()
    height, width = 2.0 * pontoon_centroid, PONTOON_WIDTH
    arm = pontoon_volume / (2.0 * height * width)  # clear length beyond the column surface
    length = radius + arm
    z_c = -draft + pontoon_centroid
    boxes = []
    for axis in (0, 1):  # along -x, then along -y
        size = (length, width, height) if axis == 0 else (width, length, height)
        center = (-length / 2.0, 0.0, z_c) if axis == 0 else (0.0, -length / 2.0, z_c)
        res = tuple(max(2, math.ceil(s / panel)) for s in size)
        boxes.append((cpt.mesh_parallelepiped(size=size, center=center, resolution=res),
                      size, center))

    def inside_box(points, size, center, tol):
        return np.all(np.abs(points - np.asarray(center)) < np.asarray(size) / 2.0 - tol, axis=1)

    keep = np.ones(column.nb_faces, dtype=bool)
    for _, size, center in boxes:
        keep &= ~inside_box(column.faces_centers, size, center, 1e-6)
    parts = [column.extract_faces(np.flatnonzero(keep))]
    for box, _size, center in boxes:
        pts = box.faces_centers
        keep = np.hypot(pts[:, 0], pts[:, 1]) >= radius - 1e-6
        for _, size2, center2 in boxes:
            if center2 is not center:
                keep &= ~inside_box(pts, size2, center2, 1e-6)
        parts.append(box.extract_faces(np.flatnonzero(keep)))
    return cpt.Mesh.join_meshes(*parts), lid


def _solve(body, omegas: Sequence[float], depth: float, rho: float, g: float,
           dofs: Sequence[str]):
    import capytaine as cpt  # optional extra: bem

    problems = []
    for w in omegas:
        problems.append(cpt.DiffractionProblem(body=body, omega=float(w), wave_direction=0.0,
                                               water_depth=depth, rho=rho, g=g))
        problems += [cpt.RadiationProblem(body=body, omega=float(w), radiating_dof=d,
                                          water_depth=depth, rho=rho, g=g) for d in dofs]
    solver = cpt.BEMSolver()
    return solver.solve_all(problems, keep_details=True, progress_bar=False)


def _drift_from_results(results, omegas, dofs, mass, stiffness, depth, rho):
    """Per frequency, from solved problems: ``D`` [N/m^2] of the free body (energy and
    momentum forms; empty without dofs), of the fixed body (both forms), and the RAO."""
    from capytaine.post_pro import compute_kochin  # optional extra: bem

    theta = 2.0 * math.pi * np.arange(N_THETA) / N_THETA
    n = len(dofs)
    per_omega = 1 + n
    drift, fixed, rao = [], [], []
    for i, w in enumerate(omegas):
        block = results[i * per_omega:(i + 1) * per_omega]
        diff, rads = block[0], block[1:]
        kochin = compute_kochin(diff, theta)
        fixed.append([far_field_surge_drift(kochin, theta, w, diff.wavenumber, depth, rho, f)
                      for f in ("energy", "momentum")])
        if n:
            added = np.array([[r.added_masses[d] for d in dofs] for r in rads])
            damping = np.array([[r.radiation_dampings[d] for d in dofs] for r in rads])
            force = np.array([diff.forces[d] for d in dofs])
            force = force + np.array([_froude_krylov(diff, d) for d in dofs])
            # rows of `added` are radiating dofs, columns influenced dofs: transpose
            impedance = (-w * w * (mass + added.T) - 1j * w * damping.T + stiffness)
            x = np.linalg.solve(impedance, force)
            for r, xd in zip(rads, x, strict=True):
                kochin = kochin + xd * compute_kochin(r, theta)
            rao.append(x)
            drift.append([far_field_surge_drift(kochin, theta, w, diff.wavenumber, depth, rho,
                                                f) for f in ("energy", "momentum")])
    return np.array(drift), np.array(fixed), np.array(rao)


def _froude_krylov(diffraction_result, dof: str) -> complex:
    import capytaine as cpt  # optional extra: bem

    fk = cpt.bem.airy_waves.froude_krylov_force(diffraction_result.problem)
    return complex(fk[dof])


def bottom_mounted_cylinder_drift(radius: float, depth: float, omegas: Sequence[float],
                                  panel: float, rho: float = 1025.0,
                                  g: float = 9.81) -> np.ndarray:
    """Mean surge drift ``D`` [N/m^2] of a fixed bottom-mounted cylinder by BEM.

    Parameters
    ----------
    radius : float
        Cylinder radius [m].
    depth : float
        Water depth [m]; the cylinder stands on the seabed and pierces the surface.
    omegas : sequence of float
        Wave angular frequencies [rad/s].
    panel : float
        Target panel size [m].
    rho, g : float
        Water density [kg/m^3], gravity [m/s^2].
    """
    import capytaine as cpt  # optional extra: bem

    mesh, lid = _column_mesh(radius, depth, panel, bottom=False)
    body = cpt.FloatingBody(mesh=mesh, lid_mesh=lid, dofs=cpt.rigid_body_dofs(only=["Surge"]))
    results = _solve(body, omegas, depth, rho, g, dofs=())
    _, fixed, _ = _drift_from_results(results, omegas, (), None, None, depth, rho)
    return fixed[:, 0]


def _hull_matrices(config) -> tuple[np.ndarray, np.ndarray]:
    """Mass [kg, kg m, kg m^2] and stiffness matrices of (surge of the pin, pitch about it)."""
    hull = config.hull
    m, zg = hull.mass, hull.cg_height
    inertia = hull.inertia_cm + m * zg * zg
    mass = np.array([[m, m * zg], [m * zg, inertia]])
    stiffness = np.diag([config.tension_top_still / config.tendon.length,
                         config.pitch_restoring])
    return mass, stiffness


def hull_drift(config, omegas: Sequence[float], panel: float) -> dict[str, object]:
    """Mean surge drift ``D(omega)`` [N/m^2] of a configuration's hull in deep water.

    Parameters
    ----------
    config : TLPConfig
        The configuration (hull geometry, mass, restoring).
    omegas : sequence of float
        Wave angular frequencies [rad/s].
    panel : float
        Target panel size [m].

    Returns
    -------
    dict
        ``drift`` [N/m^2]: the hull free in surge and pitch about the keel pin (RAO from its
        mass matrix, the tendon's pendulum stiffness ``P_top / l`` and
        ``TLPConfig.pitch_restoring``), energy form; ``drift_momentum``: the same by the
        momentum form (a check: the two agree where the BEM conserves energy);
        ``drift_fixed``, ``drift_fixed_momentum`` [N/m^2]: the hull held fixed
        (diffraction only); ``surge_rao`` [m/m] and ``pitch_rao`` [rad/m]: complex motion
        amplitudes per unit wave amplitude; ``n_panels``: panels on the hull (lid excluded).
    """
    import capytaine as cpt  # optional extra: bem

    hull = config.hull
    mesh, lid = _hull_mesh(hull.outer_diameter, config.draft, hull.pontoon_volume,
                           hull.pontoon_centroid_height, panel)
    dofs = ("Surge", "Pitch")
    body = cpt.FloatingBody(
        mesh=mesh, lid_mesh=lid,
        dofs=cpt.rigid_body_dofs(only=list(dofs), rotation_center=(0, 0, -config.draft)),
    )
    rho, g = config.site.water_density, config.site.gravity
    results = _solve(body, omegas, np.inf, rho, g, dofs)
    mass, stiffness = _hull_matrices(config)
    drift, fixed, rao = _drift_from_results(results, omegas, dofs, mass, stiffness, np.inf, rho)
    return {"drift": drift[:, 0], "drift_momentum": drift[:, 1], "drift_fixed": fixed[:, 0],
            "drift_fixed_momentum": fixed[:, 1], "surge_rao": rao[:, 0],
            "pitch_rao": rao[:, 1], "n_panels": int(mesh.nb_faces)}


# -------------------------------------------------------------------------------- the table
def _preset_hulls() -> list[tuple[str, list[str], object]]:
    """Distinct preset hulls: (entry name, presets sharing it, a configuration)."""
    from ..params import presets

    entries: list[tuple[str, list[str], object]] = []
    for name in presets.NAMES:
        config = presets.by_name(name)
        for entry in entries:
            if config_geometry(entry[2]) == config_geometry(config):
                entry[1].append(name)
                break
        else:
            entries.append((name, [name], config))
    return entries


def default_panel(diameter: float) -> float:
    """Panel size [m] used for a column of ``diameter`` [m]: ``min(2.5, max(1.2, D / 8))``
    (at least 25 panels around the column, at least 6 per wavelength at 2 rad/s)."""
    return min(2.5, max(1.2, diameter / 8.0))


def table_entry(name: str, presets_: Sequence[str], config, omegas: Sequence[float],
                check_omegas: Sequence[float], refine: float = 1.4) -> dict[str, object]:
    """One hull's entry of the table, with a mesh-convergence check at ``check_omegas``
    (panel size divided by ``refine``)."""
    import capytaine as cpt  # optional extra: bem

    panel = default_panel(config.hull.outer_diameter)
    start = time.perf_counter()
    main_run = hull_drift(config, omegas, panel)
    elapsed = time.perf_counter() - start
    fine = hull_drift(config, check_omegas, panel / refine)
    coarse_at = np.interp(check_omegas, omegas, main_run["drift"])
    hull = config.hull
    return {
        "name": name,
        "presets": list(presets_),
        "geometry": config_geometry(config),
        "hull_mass": hull.mass,
        "cg_height": hull.cg_height,
        "pitch_restoring": config.pitch_restoring,
        "surge_stiffness": config.tension_top_still / config.tendon.length,
        "water_depth": "infinite (deep water)",
        "motions": "surge and pitch about the keel pin free, heave restrained",
        "panel_size": panel,
        "n_panels": main_run["n_panels"],
        "solve_seconds": round(elapsed, 1),
        "capytaine_version": cpt.__version__,
        "omega": [float(w) for w in omegas],
        "drift_coefficient": [float(d) for d in main_run["drift"]],
        "drift_coefficient_momentum_form": [float(d) for d in main_run["drift_momentum"]],
        "drift_coefficient_fixed": [float(d) for d in main_run["drift_fixed"]],
        "drift_coefficient_fixed_momentum_form": [
            float(d) for d in main_run["drift_fixed_momentum"]],
        "surge_rao_abs": [float(abs(x)) for x in main_run["surge_rao"]],
        "pitch_rao_abs": [float(abs(x)) for x in main_run["pitch_rao"]],
        "convergence": {
            "panel_size": panel / refine,
            "n_panels": fine["n_panels"],
            "omega": [float(w) for w in check_omegas],
            "drift_coefficient": [float(d) for d in fine["drift"]],
            "drift_coefficient_main_mesh": [float(d) for d in coarse_at],
            "drift_coefficient_momentum_form": [float(d) for d in fine["drift_momentum"]],
        },
    }


def _write(table: dict[str, object], path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path, "w", encoding="utf-8") as f:
        f.write(json.dumps(table, indent=1) + "\n")


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: compute the drift coefficient table (see ``--help``)."""
    parser = argparse.ArgumentParser(
        prog="python -m tlp_env.sea.drift_bem",
        description="Mean surge wave drift coefficients D(omega) [N/m^2] (mean force D a^2 in "
                    "regular waves of amplitude a [m]) of the preset hulls, by Capytaine BEM "
                    "and the far-field momentum formula, deep water. Frequencies in rad/s.")
    parser.add_argument("--out", type=Path, default=TABLE_PATH, help="table file (JSON)")
    parser.add_argument("--hull", action="append", default=None,
                        help="only this preset's hull (repeatable); default: every preset")
    parser.add_argument("--config", type=Path, default=None,
                        help="a TLPConfig JSON file (TLPConfig.to_dict): add or replace its "
                             "hull's entry in --out instead of the presets")
    parser.add_argument("--omega-step", type=float, default=0.05,
                        help="frequency step [rad/s] on 0.2-2.0 rad/s (default 0.05)")
    args = parser.parse_args(argv)

    omegas = [round(float(w), 4) for w in np.arange(0.2, 2.0 + 1e-9, args.omega_step)]
    check = [0.4, 0.6, 0.8, 1.2, 1.6, 2.0]
    if args.config is not None:
        from ..params.config import TLPConfig

        config = TLPConfig.from_dict(json.loads(args.config.read_text(encoding="utf-8")))
        hulls = [(args.config.stem, [], config)]
    else:
        hulls = [h for h in _preset_hulls() if args.hull is None or h[0] in args.hull]
    if args.out.exists():
        table = json.loads(args.out.read_text(encoding="utf-8"))
    else:
        table = {"format": "tlp-env drift coefficients", "version": 1, "hulls": []}
    table.update({
        "description": "Mean surge wave drift coefficient D(omega): mean surge force D a^2 [N] "
                       "in regular waves of amplitude a [m] travelling along +surge.",
        "units": {"omega": "rad/s", "drift_coefficient": "N/m^2", "geometry": "m, m^3, kg/m^3",
                  "surge_rao_abs": "m/m", "pitch_rao_abs": "rad/m"},
        "method": "Capytaine linear potential-flow BEM with an interior lid, deep water; "
                  "far-field formula on the Kochin function (energy form of Maruo 1960; the "
                  "momentum form is stored as a check); tlp_env.sea.drift_bem",
        "made_by": "python -m tlp_env.sea.drift_bem",
    })
    for name, presets_, config in hulls:
        print(f"{name}: D = {config.hull.outer_diameter:.3f} m ...", file=sys.stderr, flush=True)
        entry = table_entry(name, presets_, config, omegas, check)
        table["hulls"] = [h for h in table["hulls"]
                          if h["geometry"] != entry["geometry"]] + [entry]
        _write(table, args.out)
        conv = entry["convergence"]
        for w, d1, d2 in zip(conv["omega"], conv["drift_coefficient_main_mesh"],
                             conv["drift_coefficient"], strict=True):
            print(f"  omega {w:4.2f}: D = {d1:10.1f} / {d2:10.1f} N/m^2 (main / fine mesh)",
                  file=sys.stderr, flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
