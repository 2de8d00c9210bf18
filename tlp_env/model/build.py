"""Set-up layer: packs a :class:`~tlp_env.params.config.TLPConfig` and a
:class:`~tlp_env.sea.SeaState` into the flat arrays of the kernels
(:class:`~tlp_env.model.model.Model`) and solves the static equilibrium.

This is the single copy of the physics set-up: :func:`tlp_env.simulate`, the Gymnasium
environment and the campaigns all go through :func:`build_model`. Besides the tendon, the
hull and the waves it sets up the low-frequency loads: the gusts (random-phase components
of the sea state's wind spectrum, :mod:`tlp_env.sea.gusts`), the slowly varying current
(:mod:`tlp_env.sea.current_variation`) and the wave drift (:mod:`tlp_env.sea.drift`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import scipy.linalg

from ..base.validation import ValidationError
from ..params.config import TLPConfig
from ..physics.layout import (
    FP_ACT_MAX,
    FP_ACT_MIN,
    FP_ACT_RATE,
    FP_ACT_TAU,
    FP_AO,
    FP_AWP,
    FP_CD_HULL,
    FP_CD_TENDON,
    FP_CD_WIND,
    FP_CM_HULL,
    FP_CM_TENDON,
    FP_CUR_DT,
    FP_CUR_DUR,
    FP_CUR_FROM,
    FP_CUR_START,
    FP_CUR_TF_MID,
    FP_CUR_TO,
    FP_CUR_WIND,
    FP_CUR_WP_MID,
    FP_CURRENT_HULL,
    FP_CURRENT_SURFACE,
    FP_DEPTH,
    FP_DH,
    FP_DLEV,
    FP_DO,
    FP_DRIFT_TAIL,
    FP_DT,
    FP_FK,
    FP_G,
    FP_GUST_DT,
    FP_GUST_LEVELS,
    FP_GUST_LN_RATIO,
    FP_GUST_REF_LEVEL,
    FP_GUST_Z0,
    FP_IWP,
    FP_KIN_DT,
    FP_KPHI,
    FP_LENGTH,
    FP_LEV0,
    FP_LH,
    FP_MASS,
    FP_PONTOON_MORISON,
    FP_RAMP,
    FP_RHO,
    FP_RHO_AIR,
    FP_SEG,
    FP_SIZE,
    FP_TOP_COEF,
    FP_TOP_ZETA,
    FP_VP,
    FP_WET_WEIGHT,
    FP_WIND_MEAN_REF,
    FP_WIND_REF,
    FP_WP_KIND,
    FP_WP_SHAPE,
    FP_WP_UREF,
    FP_WP_ZFLOOR,
    FP_WP_ZREF,
    FP_Y_HULL_REF,
    FP_ZG,
    FP_ZP,
    IP_CUR_VARIES,
    IP_DRIFT,
    IP_GUST_EVERY,
    IP_KIN_AT,
    IP_KIN_EVERY,
    IP_N,
    IP_NCOMP,
    IP_NGUST,
    IP_NLEV,
    IP_SIZE,
)
from ..physics.statics import solve_static
from ..sea import (
    SeaState,
    WaveComponents,
    current_variation,
    current_velocity,
    depth_factors,
    drift,
    gusts,
    pressure_factor,
    wave_components,
)
from .model import Actuator, Model, parse_tendon_loads
from .timestep import resolution_message, stable_dt, step_tension, wave_resolution_dt

__all__ = ["build_model"]


def _hull_mass_matrix(cfg: TLPConfig) -> tuple[float, float, float]:
    """(M_yy, M_y_phi, M_phi_phi) of the hull about the pin, with strip-theory added mass."""
    h, rho = cfg.hull, cfg.site.water_density
    t = cfg.draft
    ca = cfg.hydro.hull_ca
    ma = ca * rho * h.waterplane_area
    myy = h.mass + ma * t
    myp = h.mass * h.cg_height + ma * t * t / 2.0
    mpp = h.inertia_cm + h.mass * h.cg_height**2 + ma * t**3 / 3.0
    if cfg.hydro.pontoon_added_mass and h.pontoon_volume > 0.0:
        mp = ca * rho * h.pontoon_volume
        zp = h.pontoon_centroid_height
        myy += mp
        myp += mp * zp
        mpp += mp * zp * zp
    return myy, myp, mpp


def _bending_band(n: int, ei: float, h: float) -> np.ndarray:
    """Band (3, n + 1) of the bending stiffness ``K = EI / h^3 D^T D`` over ``z``.

    ``D`` takes second differences at interior nodes 1..N-1 (zero curvature, i.e. zero
    moment, at the pinned ends); node 0 is fixed and removed; the pitch row is zero.
    """
    m = n + 1
    d = np.zeros((n - 1, n + 1))  # over nodes 0..N; rows: curvature at nodes 1..N-1
    for i in range(1, n):
        d[i - 1, i - 1:i + 2] = (1.0, -2.0, 1.0)
    k = np.zeros((m, m))
    k[:n, :n] = (d.T @ d)[1:, 1:]  # small integers: exact
    k *= ei / h**3
    band = np.zeros((3, m))
    band[0] = np.diag(k)
    band[1, : m - 1] = np.diag(k, -1)
    band[2, : m - 2] = np.diag(k, -2)
    return band


#: Cap of the steps per kinematics or gust interval [-]: more than any run may take
#: (``tlp_env.model.simulate.MAX_TIME_STEPS``), and within the kernels' int64 parameters (a time
#: step made tiny by extreme inputs, e.g. ``hydro.cd = 1e30``, would overflow them before
#: the run-size check could say so).
MAX_STEPS_PER_INTERVAL = 2**31


def _steps_per_interval(interval: float, dt: float) -> int:
    """Whole time steps ``dt`` [s] in an interpolation interval of about ``interval`` [s]:
    at least 1, at most :data:`MAX_STEPS_PER_INTERVAL`."""
    return max(1, min(int(interval / dt), MAX_STEPS_PER_INTERVAL))


def _hermite_steps(omega: np.ndarray, tolerance: float, dt: float) -> int:
    """Time steps between exact evaluations of components of frequencies ``omega`` [rad/s]
    (cubic Hermite in between, relative error ``tolerance``: ``(384 tol)^(1/4) /
    max(omega)`` [s]); 1,000,000 without components."""
    if not omega.shape[0]:
        return 1_000_000
    return _steps_per_interval((384.0 * tolerance) ** 0.25 / float(np.max(omega)), dt)


def _lowest_keel(length: float, keel_static: float, surge_static: float,
                 actuator: Actuator) -> float:
    """Lowest keel height [m] a run can reach: the static keel ``L_s`` less the full
    tensioner stroke, the extra set-down of a straight tendon whose surge grows from the
    static ``|y_s|`` by 5 % of the tendon length ``l``, and 0.5 m:
    ``L_s - stroke - [sqrt(l^2 - y_s^2) - sqrt(l^2 - (|y_s| + 0.05 l)^2)] - 0.5``."""
    y_s = min(abs(surge_static), 0.9 * length)
    y_d = min(y_s + 0.05 * length, 0.95 * length)
    extra = math.sqrt(length**2 - y_s**2) - math.sqrt(length**2 - y_d**2)
    return keel_static - actuator.stroke_max - extra - 0.5


def build_model(cfg: TLPConfig, sea: SeaState | None = None, *, tendon_loads: Any = "all",
                sync_dt: float | None = None, actuator: Actuator | None = None,
                static_tension: float = 0.0) -> Model:
    """Build the kernel arrays for a configuration and sea state.

    Parameters
    ----------
    cfg : TLPConfig
        The platform.
    sea : SeaState, optional
        Waves, current and wind (default: still water).
    tendon_loads : {"all", "hull"} or int
        The paper's load cases: fluid loads on the whole tendon, on the hull only, or on the
        hull and the top ``k`` tendon nodes.
    sync_dt : float, optional
        An interval [s] (output or control step) that must be a whole number of time steps;
        the time step is lowered to divide it.
    actuator : Actuator, optional
        Tensioner limits (default: locked).
    static_tension : float
        The largest axial tension [N] of the static equilibrium, if known (internal: a model
        whose equilibrium tension outgrows the time step's margin is rebuilt with it, see
        :func:`tlp_env.model.timestep.stable_dt`).
    """
    if not isinstance(cfg, TLPConfig):
        raise ValueError(f"cfg must be a TLPConfig, got {type(cfg).__name__}")
    sea = SeaState() if sea is None else sea
    if not isinstance(sea, SeaState):
        raise ValueError(f"sea must be a SeaState, got {type(sea).__name__}")
    actuator = Actuator() if actuator is None else actuator
    num, hydro, site = cfg.numerics, cfg.hydro, cfg.site
    n = num.n_nodes - 1
    length = cfg.tendon.length
    h = length / n
    rho, g, depth = site.water_density, site.gravity, site.depth
    mask = parse_tendon_loads(tendon_loads, n)

    comps = wave_components(sea, depth, g) if sea.has_waves else None
    mbar = cfg.tendon_mass_per_length + cfg.tendon_added_mass_per_length
    hull_block = _hull_mass_matrix(cfg)
    if not (math.isfinite(mbar) and all(math.isfinite(x) for x in hull_block)):
        hy = cfg.hydro
        raise ValidationError("hydro.cm", (
            f"hydro.cm (added-mass coefficients: tendon {hy.tendon_ca:g}, hull {hy.hull_ca:g}) "
            "and the masses give a mass matrix beyond floating point; C_A = C_M - 1 of a "
            "cylinder is about 1"))
    dt_undamped, dt_drag = stable_dt(cfg, sea, actuator, mbar, h, hull_block, comps,
                                     static_tension)
    dt_stable = min(dt_undamped, dt_drag)
    dt_sea = wave_resolution_dt(sea, comps)
    if num.dt is None:
        # cfl is the margin of the undamped bound; the drag bound has its own (in the speed);
        # the step resolves the shortest wave component (timestep.STEPS_PER_WAVE_PERIOD)
        dt = min(num.cfl * dt_undamped, dt_drag, dt_sea)
    else:
        dt = float(num.dt)
        dt_max = min(0.95 * dt_undamped, dt_drag)
        if dt > dt_max:
            raise ValueError(
                f"numerics.dt must be <= {dt_max:.4g} s (95 % of the explicit "
                f"stability limit of this model, and its explicit-drag limit), got {dt}"
            )
        if dt > dt_sea:
            raise ValueError(resolution_message(sea, dt, dt_sea))
    if sync_dt is not None:
        ratio = sync_dt / dt
        k = max(1, math.ceil(ratio - 1e-9))
        dt = sync_dt / k

    ncomp = 0 if comps is None else comps.omega.shape[0]
    kin_every = _hermite_steps(comps.omega if ncomp else np.zeros(0),
                               num.kinematics_tolerance, dt)
    fp = np.zeros(FP_SIZE)
    fp[FP_SEG] = h
    fp[FP_LENGTH] = length
    fp[FP_WET_WEIGHT] = cfg.tendon_wet_weight_per_length
    fp[FP_RHO] = rho
    fp[FP_G] = g
    fp[FP_DEPTH] = depth
    fp[FP_AWP] = cfg.hull.waterplane_area
    fp[FP_IWP] = cfg.hull.waterplane_inertia
    fp[FP_VP] = cfg.hull.pontoon_volume
    fp[FP_ZP] = cfg.hull.pontoon_centroid_height
    fp[FP_MASS] = cfg.hull.mass
    fp[FP_ZG] = cfg.hull.cg_height
    fp[FP_KPHI] = cfg.hull.pitch_stiffness
    fp[FP_LH] = cfg.hull.length
    fp[FP_DH] = cfg.hull.outer_diameter
    fp[FP_CD_HULL] = hydro.hull_cd
    fp[FP_CM_HULL] = hydro.hull_cm
    fp[FP_CD_TENDON] = hydro.tendon_cd
    fp[FP_CM_TENDON] = hydro.tendon_cm
    fp[FP_DO] = cfg.tendon.outer_diameter
    fp[FP_AO] = cfg.tendon.outer_area
    fp[FP_RHO_AIR] = site.air_density
    fp[FP_CD_WIND] = hydro.cd_wind
    fp[FP_RAMP] = num.ramp_duration
    fp[FP_DT] = dt
    fp[FP_ACT_TAU] = actuator.time_constant
    fp[FP_ACT_RATE] = actuator.rate_max
    fp[FP_ACT_MIN] = actuator.stroke_min
    fp[FP_ACT_MAX] = actuator.stroke_max
    fp[FP_FK] = 1.0 if hydro.vertical_wave_force == "froude_krylov" else 0.0
    fp[FP_PONTOON_MORISON] = 1.0 if hydro.pontoon_added_mass else 0.0
    fp[FP_KIN_DT] = kin_every * dt
    # ---- the current: eq 102, scaled with the surface tidal current u_t(t) when it varies
    # (an eddy ramp or the Ornstein-Uhlenbeck variation); the static start uses u_t(0)
    varies = sea.current_std > 0.0 or (sea.current_ramp_to is not None
                                       and sea.current_ramp_to != sea.current_tidal)

    def current(x: Any) -> np.ndarray:
        if not varies:
            return current_velocity(sea, x, depth)
        return current_variation.current_velocity_at(sea, x, depth, 0.0)

    mid = 0.5 * (depth + length)
    fp[FP_CURRENT_HULL] = current(mid)
    fp[FP_CURRENT_SURFACE] = current(depth)
    ramp = current_variation.current_ramp(sea)
    fp[FP_CUR_FROM], fp[FP_CUR_TO] = ramp.u_from, ramp.u_to
    fp[FP_CUR_START], fp[FP_CUR_DUR] = ramp.start, ramp.duration
    fp[FP_CUR_DT] = current_variation.knot_interval(sea)
    tf_mid, wp_mid = current_variation.current_profile_parts(sea, np.array([mid]), depth)
    fp[FP_CUR_TF_MID], fp[FP_CUR_WP_MID] = float(tf_mid[0]), float(wp_mid[0])
    fp[FP_CUR_WIND] = sea.current_wind
    # ---- the wind: mean profile, gusts at each level (tlp_env.sea.gusts), the topsides
    profile = gusts.wind_profile(sea)
    fp[FP_WP_KIND], fp[FP_WP_UREF], fp[FP_WP_ZREF] = profile.kind, profile.u_ref, profile.z_ref
    fp[FP_WP_SHAPE], fp[FP_WP_ZFLOOR] = profile.shape, profile.z_floor
    fp[FP_WIND_REF] = sea.wind_reference_height
    fp[FP_WIND_MEAN_REF] = gusts.mean_wind_speed(sea, sea.wind_reference_height)
    hull = cfg.hull
    fp[FP_TOP_COEF] = 0.5 * site.air_density * hull.topsides_cd * hull.topsides_area
    fp[FP_TOP_ZETA] = hull.topsides_height + cfg.draft
    deck = hull.topsides_height if fp[FP_TOP_COEF] > 0.0 else None
    glev = gusts.gust_levels(sea, deck, max(hull.length - cfg.draft, deck or 0.0))
    gust = gusts.level_components(sea, glev)
    fp[FP_GUST_Z0], fp[FP_GUST_LN_RATIO] = glev.z0, np.log(glev.ratio)
    fp[FP_GUST_LEVELS] = glev.count if gust.omega.shape[0] else 0
    fp[FP_GUST_REF_LEVEL] = glev.reference
    n_gust = gust.omega.shape[0]
    gust_every = _hermite_steps(gust.omega, num.kinematics_tolerance, dt)  # as the waves
    fp[FP_GUST_DT] = gust_every * dt
    nlev = num.hull_levels
    eta_max = 1.5 * sea.hs + 1.0
    if num.hull_level_span == "legacy":
        lev0 = (length - actuator.stroke_max - 0.05 * length - 2.0) * depth / (depth + eta_max)
    else:  # provisional (straight tendon at rest), placed on the static offset below
        lev0 = _lowest_keel(length, length, 0.0, actuator) * depth / (depth + eta_max)
    fp[FP_LEV0] = lev0
    fp[FP_DLEV] = (depth - lev0) / (nlev - 1)
    ip = np.zeros(IP_SIZE, dtype=np.int64)
    ip[IP_N] = n
    ip[IP_NLEV] = nlev
    ip[IP_KIN_EVERY] = kin_every
    ip[IP_NCOMP] = ncomp
    ip[IP_KIN_AT] = 1 if num.kinematics_at == "instantaneous" else 0
    ip[IP_NGUST] = n_gust
    ip[IP_GUST_EVERY] = gust_every
    ip[IP_CUR_VARIES] = 1 if varies else 0
    ip[IP_DRIFT] = 1 if (hydro.wave_drift and ncomp) else 0

    levels = lev0 + np.arange(nlev) * fp[FP_DLEV]
    uc_lev = current(np.minimum(levels, depth))
    m = n + 1
    mdiag = np.full(m, mbar * h)
    mdiag[n - 1] = 0.5 * mbar * h + hull_block[0]
    mdiag[n] = hull_block[2]
    moff = hull_block[1]
    kband = _bending_band(n, cfg.tendon.bending_stiffness, h)
    a_band = kband * (0.25 * dt * dt)
    a_band[0] += mdiag
    a_band[1, n - 1] += moff
    chol = scipy.linalg.cholesky_banded(a_band, lower=True)
    chol[0] = 1.0 / chol[0]  # the kernel multiplies by the reciprocal diagonal

    model = Model(
        cfg=cfg, sea=sea, tendon_loads=tendon_loads, n=n, fp=fp, ip=ip,
        omega=np.zeros(max(ncomp, 1)),
        tabs=(np.zeros((m, 4, 1)), np.zeros((nlev, 4, 1)), np.zeros((1, 4, 1)),
              np.zeros((0, 4, 1))),
        nacts=(np.zeros(m, dtype=np.int64), np.zeros(nlev, dtype=np.int64),
               np.zeros(1, dtype=np.int64), np.zeros(0, dtype=np.int64)),
        uc_node=np.zeros(m), uc_lev=uc_lev, mask=mask, mdiag=mdiag, moff=moff, kband=kband,
        chol=chol, dt=dt, dt_stable=dt_stable, kin_every=kin_every, z_static=np.zeros(m),
        x_ref=np.arange(m) * h, y_ref=np.zeros(m), actuator=actuator, components=comps,
    )
    def solve(z0: np.ndarray | None) -> tuple[np.ndarray, dict]:
        model.z_static, model.static_info = solve_static(model, z0=z0)
        return model.z_static, model.static_info

    # current on the straight tendon first, then at the static shape
    model.uc_node = current(np.arange(m) * h)
    z_static, info = solve(None)
    x_ref = np.concatenate([[0.0], np.cumsum(info["dx"][1:])])
    model.x_ref = x_ref
    model.y_ref = np.concatenate([[0.0], z_static[:n]])
    model.uc_node = current(x_ref)
    if model.uc_node.shape[0] and np.any(model.uc_node != 0.0):
        z_static, info = solve(z_static)
    if num.hull_level_span == "wetted":
        keel = _lowest_keel(length, float(info["L"]), float(z_static[n - 1]), actuator)
        lev0 = keel * depth / (depth + eta_max)
        fp[FP_LEV0] = lev0
        fp[FP_DLEV] = (depth - lev0) / (nlev - 1)
        levels = lev0 + np.arange(nlev) * fp[FP_DLEV]
        model.uc_lev = current(np.minimum(levels, depth))
        z_static, info = solve(z_static)
    tension = max(float(info["T_top"]), float(info["T_bottom"]))
    if step_tension(cfg, sea, actuator, tension) > \
            1.001 * step_tension(cfg, sea, actuator, static_tension):
        # the mean loads raise the tension past the margin the step assumed: rebuild with it
        return build_model(cfg, sea, tendon_loads=tendon_loads, sync_dt=sync_dt,
                           actuator=actuator, static_tension=tension)
    fp[FP_Y_HULL_REF] = model.y_ref[-1]
    if ncomp:
        _wave_tables(model, comps, levels, float(info["L"]))
    if n_gust:
        model.gust_omega = np.ascontiguousarray(gust.omega)
        model.gust_acos = np.ascontiguousarray(gust.amplitude * np.cos(gust.phase))  # (L, N)
        model.gust_asin = np.ascontiguousarray(gust.amplitude * np.sin(gust.phase))
        model.gust_cstep = np.cos(gust.omega * fp[FP_GUST_DT])
        model.gust_sstep = np.sin(gust.omega * fp[FP_GUST_DT])
    if varies:
        model.tf_node, model.wp_node = (np.ascontiguousarray(a) for a in
                                        current_variation.current_profile_parts(sea, x_ref,
                                                                                depth))
        model.tf_lev, model.wp_lev = (np.ascontiguousarray(a) for a in
                                      current_variation.current_profile_parts(
                                          sea, np.minimum(levels, depth), depth))
        if sea.current_std > 0.0:
            model.current_variation = current_variation.CurrentVariation(sea)
            model.ensure_current_until(0.0)
    model._arrays = None
    return model


def _wave_tables(model: Model, comps: WaveComponents, levels: np.ndarray,
                 keel_height: float) -> None:
    """Fill the coefficient tables of the wave kinematics at tendon nodes, hull levels and
    the surface point (wave elevation and its keel-pressure-attenuated counterpart)."""
    depth = model.cfg.site.depth
    om, k, a, eps = comps.omega, comps.k, comps.amplitude, comps.phase
    ncomp = om.shape[0]

    def table(xs: np.ndarray, ys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        fc, fs = depth_factors(k[None, :], xs[:, None], depth)
        ph = k[None, :] * ys[:, None] + eps[None, :]
        c, s = np.cos(ph), np.sin(ph)
        aw = (a * om)[None, :]
        tab = np.empty((xs.shape[0], 4, ncomp))
        tab[:, 0] = aw * fc * c
        tab[:, 1] = aw * fc * s
        tab[:, 2] = aw * fs * c
        tab[:, 3] = aw * fs * s
        # components are sorted by frequency, so depth attenuation only grows along a row:
        # keep the leading components that matter at this point
        mag = np.abs(aw * np.maximum(fc, fs))
        scale = np.sum(np.abs(aw)) + 1e-300
        significant = mag > 1e-7 * scale
        nact = np.where(significant.any(axis=1),
                        ncomp - np.argmax(significant[:, ::-1], axis=1), 0)
        return tab, nact.astype(np.int64)

    tab_t, nact_t = table(model.x_ref, model.y_ref)
    y_hull = model.y_ref[-1]
    tab_h, nact_h = table(levels, np.full(levels.shape, y_hull))
    ph = k * y_hull + eps
    c, s = np.cos(ph), np.sin(ph)
    kfac = pressure_factor(k, np.array(keel_height), depth)
    tab_s = np.empty((1, 4, ncomp))
    tab_s[0, 0] = a * c
    tab_s[0, 1] = a * s
    tab_s[0, 2] = -a * kfac * s
    tab_s[0, 3] = a * kfac * c
    # frequencies [rad/s], then wave numbers [rad/m] (kinematics.kinematics_exact)
    model.omega = np.ascontiguousarray(np.concatenate([om, k]), dtype=float)
    # the two sums of Newman's approximation (tlp_env.sea.drift): rows (A cos, A sin, A cos,
    # A sin) of the phase k y + eps at the hull give (Re, ., Im, .) of sum A e^{i theta}
    tab_d = np.zeros((0, 4, ncomp))
    if model.cfg.hydro.wave_drift:
        coefficients = drift.component_drift_coefficients(comps, drift.drift_table(model.cfg),
                                                          model.sea)
        model.fp[FP_DRIFT_TAIL] = coefficients.tail
        tab_d = np.empty((2, 4, ncomp))
        for row, amp in enumerate((coefficients.amplitude, coefficients.weighted)):
            tab_d[row, 0] = amp * c
            tab_d[row, 1] = amp * s
            tab_d[row, 2] = amp * c
            tab_d[row, 3] = amp * s
    model.tabs = (np.ascontiguousarray(tab_t), np.ascontiguousarray(tab_h),
                  np.ascontiguousarray(tab_s), np.ascontiguousarray(tab_d))
    model.nacts = (nact_t, nact_h, np.array([ncomp], dtype=np.int64),
                   np.full(tab_d.shape[0], ncomp, dtype=np.int64))
