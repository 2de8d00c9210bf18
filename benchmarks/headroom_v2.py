"""Dynamic headroom of ``tlp_env/StationKeeping-v2``: how much of the passive -> best
gap a *time-varying* stroke adds over the best *constant* stroke in hindsight.

    PYTHONPATH=. python benchmarks/headroom_v2.py --episodes 20 --seed 10000000

Per test episode (``reset(seed=s)``: the sea state, the hull coefficients and the sensor
noise of seed ``s``), on the real simulator, in hindsight (no sensing involved):

* **passive**: ``tlp_env/Passive-v2``;
* **best constant**: the best of the constant actions ``--levels`` (in [-1, 1]), refined
  by a local search to 1/16 of the half stroke (:func:`refine_constant`);
* **best feedback**: a feedback law on the *true* state (the unwrapped env's
  :attr:`~tlp_env.env.TLPEnv.sim_state`, not the noisy observation: a hindsight reference,
  not a deployable controller),

      a = clip(u0 + k_v sign(y) v_f + k_x (|y| - m), -1, 1),

  ``y`` the surge [m], ``v_f`` the surge velocity [m/s] low-passed with ``--filter`` s
  (first order: the wave-frequency velocity would drive the tensioner at the waves' period
  and pay fatigue for nothing), ``m`` the mean ``|y|`` of the best constant's episode
  (hindsight). ``k_v sign(y) v`` pulls in while the hull moves away from the wellhead and
  pays out while it returns: the tension modulation ``dT`` does the work ``-dT y v / L`` on
  the surge, i.e. it damps the 117 s surge mode (parametric damping); ``k_x`` stiffens
  further out. ``(u0, k_v, k_x)`` are chosen per episode by a small grid and coordinate
  search on the real simulator (:func:`search_feedback`); ``(u0, 0, 0)`` is a constant, so
  the feedback is never below the best constant;
* **best schedule** (``--blocks N``, off by default): a piecewise-constant open-loop stroke
  over N equal blocks, coordinate search over ``--levels`` from the best constant.

The dynamic headroom is ``(best dynamic - best constant) / (best dynamic - passive)`` of the
summed returns, plain and weighted back to the site climate (``info["regime"]["weight"]``),
both lower bounds of what a preview oracle would show (the ratio grows with the top
reference). Diagnostics per episode, of the best constant's run unless named:

* the surge's mean and its standard deviation in three bands (:func:`band_std`): the trend
  (periods above ``--trend`` s: eddy ramps), the slow motion (the 117 s surge mode, slow
  drift, gusts) and the wave frequencies (below ``--split`` s);
* ``mean share``: the share of the offset term that the mean offset makes, ``m^2 / E[y^2]``;
* ``bound``: the offset term that a perfect damper of the slow band would remove,
  ``N var_slow / R^2``, at no fatigue or energy price (an upper bound of any damping);
* the best damping trial (``k_v > 0``, better than the constant or not): its slow-band
  std, the change of its offset, fatigue and energy terms from the best constant's, and
  the fraction of steps its command is clipped;
* the smallest air gap (deck above the wave elevation at the hull) and the largest top
  tension of the best constant and the best feedback.

One episode costs about ``2 + len(levels) + 6 + 15`` simulations (1 h each, about 0.7 s on
one core).
"""

from __future__ import annotations

import argparse
import itertools
import time
from collections.abc import Callable
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

import tlp_env  # noqa: F401  (registers the ids)
from tlp_env.env import DEFAULT_TENSIONER, ENV_ID_PASSIVE_V2, ENV_ID_STATION_KEEPING_V2
from tlp_env.physics import quantities

TEST_SEED_START = 10_000_000
"""The first test seed (that of ``agents.sea_states``)."""
_I = {name: quantities.INDEX[name] for name in
      ("surge", "surge_velocity", "tension_top", "setdown", "wave_elevation", "stroke_command")}
#: A law: (surge [m], filtered surge velocity [m/s], step) -> action in [-1, 1] (unclipped).
Law = Callable[[float, float, int], float]


@dataclass
class Run:
    """One simulated episode: its return, cost, reward terms and records."""

    ret: float
    cost: float
    terms: dict[str, float]
    surge: np.ndarray
    tension: np.ndarray
    air_gap: np.ndarray
    clipped: float


def run_episode(env: gym.Env, seed: int, law: Law, tau: float = 0.0) -> Run:
    """Simulate the episode of ``seed`` under ``law`` on the true state; ``tau`` [s] is the
    time constant of the surge velocity's low-pass filter (0: none)."""
    u = env.unwrapped
    env.reset(seed=seed)
    steps, dt = u.max_episode_steps, u.control_dt
    freeboard = u.config.freeboard
    buf = np.zeros(len(quantities.QUANTITIES))
    values = u.sim_state.quantities(buf)
    alpha = dt / (tau + dt)
    y, vf = float(values[_I["surge"]]), float(values[_I["surge_velocity"]])
    ret = cost = 0.0
    keys = u.REWARD_KEYS
    terms = dict.fromkeys(keys, 0.0)
    surge, tension, gap = (np.empty(steps) for _ in range(3))
    n_clip = 0
    k = 0
    for k in range(steps):
        a = law(y, vf, k)
        n_clip += abs(a) > 1.0
        _, r, term, trunc, info = env.step(np.array([min(1.0, max(-1.0, a))], np.float32))
        values = u.sim_state.quantities(buf)
        y = float(values[_I["surge"]])
        vf += alpha * (float(values[_I["surge_velocity"]]) - vf)
        surge[k], tension[k] = y, values[_I["tension_top"]]
        gap[k] = freeboard - values[_I["setdown"]] - values[_I["wave_elevation"]]
        ret += float(r)
        cost += info["cost"]
        for key in keys:
            terms[key] += info[key]
        if term or trunc:
            break
    n = k + 1
    return Run(ret, cost, terms, surge[:n], tension[:n], gap[:n], n_clip / n)


def constant(level: float) -> Law:
    """The constant action ``level``."""
    return lambda y, v, k: level


def feedback(u0: float, k_v: float, k_x: float, mean_abs: float) -> Law:
    """The hindsight feedback law of the module docstring (``k_v`` [s/m], ``k_x`` [1/m])."""
    def law(y: float, v: float, k: int) -> float:
        return u0 + k_v * np.sign(y) * v + k_x * (abs(y) - mean_abs)
    return law


def schedule_law(schedule: np.ndarray, steps: int) -> Law:
    """A piecewise-constant schedule over equal blocks of ``steps``."""
    block = -(-steps // len(schedule))
    return lambda y, v, k: float(schedule[k // block])


def refine_constant(env: gym.Env, seed: int, runs: dict[float, Run]) -> float:
    """Refine the best of the constant ``runs`` (level -> run, updated in place) by a local
    search with steps 0.25, 0.125, 0.0625 in [-1, 1]; return the best level."""
    best = max(runs, key=lambda lv: runs[lv].ret)
    for step in (0.25, 0.125, 0.0625):
        for lv in (best - step, best + step):
            if -1.0 <= lv <= 1.0 and lv not in runs:
                runs[lv] = run_episode(env, seed, constant(lv))
        best = max(runs, key=lambda lv: runs[lv].ret)
    return best


def search_feedback(env: gym.Env, seed: int, u0: float, r0: float, mean_abs: float,
                    tau: float) -> tuple[tuple[float, ...], Run | None, Run]:
    """The best ``(u0, k_v, k_x)`` found from the best constant ``u0`` (return ``r0``):
    a grid of ``u0`` (the best constant and 0.125 towards the middle of the stroke, room
    for the modulation) x ``k_v`` in (0.25, 0.5, 1, 2, 4) s/m, then ``k_x`` in (0.003, 0.01,
    0.03) 1/m, then ``u0`` refined by +/-0.0625 (about 15 episodes). Also returns the best
    trial with ``k_v > 0`` (a damping policy), whether or not it beat the constant.

    The gains' scale: the slow surge velocity is about 0.05-0.1 m/s, so ``k_v`` = 1 s/m
    modulates the stroke by about 0.1 x 3 m = 0.3 m, 0.7 MN of tension; gains of 10-40 s/m
    cost 7,000-80,000 in fatigue on test seed 10000004, whose whole offset term is 517."""
    toward = -1.0 if u0 > 0 else 1.0
    best, best_run, best_r = (u0, 0.0, 0.0), None, r0
    damper: Run | None = None  # the best trial with k_v > 0, better or not

    def trial(p: tuple[float, float, float]) -> None:
        nonlocal best, best_run, best_r, damper
        run = run_episode(env, seed, feedback(*p, mean_abs), tau)
        if p[1] > 0.0 and (damper is None or run.ret > damper.ret):
            damper = run
        if run.ret > best_r:
            best, best_run, best_r = p, run, run.ret

    u0s = [float(np.clip(u0 + toward * d, -1, 1)) for d in (0.0, 0.125)]
    for a0, kv in itertools.product(dict.fromkeys(u0s), (0.25, 0.5, 1.0, 2.0, 4.0)):
        trial((a0, kv, 0.0))
    a0, kv, _ = best
    for kx in (0.003, 0.01, 0.03):
        trial((a0, kv, kx))
    a0, kv, kx = best
    for d in (-0.0625, 0.0625):
        if -1.0 <= a0 + d <= 1.0:
            trial((a0 + d, kv, kx))
    assert damper is not None
    return best, best_run, damper


def band_std(surge: np.ndarray, dt: float, split: float,
             trend: float) -> tuple[float, float, float]:
    """Standard deviations [m] of the mean-removed surge in three bands, by an FFT split:
    the trend (periods above ``trend`` s: eddy ramps, the current's slow change), the slow
    motion (between ``split`` and ``trend`` s: the 117 s surge mode, slow drift, gusts) and
    the wave-frequency motion (below ``split`` s)."""
    x = surge - surge.mean()
    spec = np.fft.rfft(x)
    freq = np.fft.rfftfreq(len(x), dt)
    parts = (freq < 1.0 / trend, (freq >= 1.0 / trend) & (freq < 1.0 / split),
             freq >= 1.0 / split)
    return tuple(float(np.fft.irfft(np.where(m, spec, 0.0), len(x)).std()) for m in parts)


def search_schedule(env: gym.Env, seed: int, level: float, r0: float, blocks: int,
                    levels: list[float], sweeps: int) -> tuple[np.ndarray, float]:
    """The best piecewise-constant schedule from the constant ``level`` (return ``r0``)."""
    steps = env.unwrapped.max_episode_steps
    schedule, best_r = np.full(blocks, level), r0
    for _ in range(sweeps):
        for b, lv in itertools.product(range(blocks), levels):
            if lv == schedule[b]:
                continue
            trial = schedule.copy()
            trial[b] = lv
            r = run_episode(env, seed, schedule_law(trial, steps)).ret
            if r > best_r:
                schedule, best_r = trial, r
    return schedule, best_r


def _regime_name(regime: dict | None) -> str:
    if not regime:
        return "-"
    eddy = regime["eddy"]
    if not regime["storm"]:
        return "calm" if eddy == "none" else f"eddy {eddy}"
    return f"storm, eddy {eddy}" if eddy != "none" else "storm, no eddy"


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=3)
    p.add_argument("--seed", type=int, default=TEST_SEED_START)
    p.add_argument("--levels", type=float, nargs="+", default=[-1, -0.5, 0, 0.5, 1])
    p.add_argument("--filter", type=float, default=15.0,
                   help="time constant [s] of the feedback's surge-velocity low-pass")
    p.add_argument("--split", type=float, default=30.0,
                   help="period [s] between the slow and the wave-frequency surge")
    p.add_argument("--trend", type=float, default=600.0,
                   help="period [s] between the surge's trend and its slow motion")
    p.add_argument("--blocks", type=int, default=0, help="open-loop schedule blocks (0: off)")
    p.add_argument("--sweeps", type=int, default=1)
    p.add_argument("--stroke", type=float, default=None,
                   help="symmetric stroke limit [m] of the tensioner (default: the env's, 3 m; "
                        "at most 20 m, v2's MAX_STROKE); rate and lag stay the default's")
    a = p.parse_args(argv)
    kwargs = {}
    if a.stroke is not None:
        t = DEFAULT_TENSIONER
        kwargs["tensioner"] = {"stroke_min": -a.stroke, "stroke_max": a.stroke,
                               "rate_max": t.rate_max, "time_constant": t.time_constant}
    active = gym.make(ENV_ID_STATION_KEEPING_V2, **kwargs)
    passive = gym.make(ENV_ID_PASSIVE_V2)
    u = active.unwrapped
    radius, dt, t0 = u.watch_circle, u.control_dt, u.tension_limits
    rows = []
    start = time.perf_counter()
    print("| seed | regime (weight) | passive | best constant | best feedback (u0, k_v, k_x) "
          "| y: mean / trend, slow, wave std [m] | mean share | bound | best damper: slow std, "
          "d offset / fatigue / energy | clipped | min air gap | max T [MN] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for seed in range(a.seed, a.seed + a.episodes):
        _, info = passive.reset(seed=seed)
        regime = info.get("regime")
        weight = regime.get("weight", 1.0) if regime else 1.0
        r_passive = run_episode(passive, seed, constant(0.0)).ret
        const = {lv: run_episode(active, seed, constant(lv)) for lv in a.levels}
        level = refine_constant(active, seed, const)
        best_c = const[level]
        mean_abs = float(np.abs(best_c.surge).mean())
        gains, fb, damper = search_feedback(active, seed, level, best_c.ret, mean_abs,
                                            a.filter)
        fb = fb or best_c
        r_sched = best_c.ret
        if a.blocks:
            _, r_sched = search_schedule(active, seed, level, best_c.ret, a.blocks, a.levels,
                                         a.sweeps)
        r_dyn = max(fb.ret, r_sched)
        y = best_c.surge
        trend, slow, fast = band_std(y, dt, a.split, a.trend)
        share = float(y.mean() ** 2 / np.mean(y ** 2)) if np.any(y) else 1.0
        bound = len(y) * slow ** 2 / radius ** 2
        damper_slow = band_std(damper.surge, dt, a.split, a.trend)[1]
        d_terms = [damper.terms[k] - best_c.terms[k]
                   for k in ("reward_offset", "reward_fatigue", "reward_energy")]
        rows.append((seed, regime, weight, r_passive, best_c.ret, r_dyn, bound, fb.ret, r_sched))
        print(f"| {seed} | {_regime_name(regime)} ({weight:.3f}) | {r_passive:.1f} | "
              f"{best_c.ret:.1f} ({level:+g}) | {fb.ret:.1f} ({gains[0]:+g}, {gains[1]:g}, "
              f"{gains[2]:g}) | {y.mean():.2f} / {trend:.2f} / {slow:.2f} / {fast:.2f} | "
              f"{share:.1%} | {bound:.1f} | {damper_slow:.2f} m, "
              f"{d_terms[0]:+.1f} / {d_terms[1]:+.1f} / {d_terms[2]:+.1f} | "
              f"{damper.clipped:.0%} | {min(best_c.air_gap.min(), fb.air_gap.min()):.1f} m | "
              f"{max(best_c.tension.max(), fb.tension.max()) / 1e6:.1f} |", flush=True)
    arr = np.array([r[3:7] for r in rows])
    w = np.array([r[2] for r in rows])
    t_allow = t0[1] * u.settings.tension_top_still
    print(f"\n(allowable top tension {t_allow / 1e6:.1f} MN = tension_limits[1] x T0; "
          f"offset scale R = {radius:g} m)")
    for name, weights in (("plain", np.ones(len(rows))), ("site-weighted", w)):
        p_, c_, d_, b_ = (weights[:, None] * arr).sum(axis=0)
        gap = d_ - p_
        head = (d_ - c_) / gap if gap > 0 else float("nan")
        ceiling = b_ / (c_ + b_ - p_)
        print(f"{name}: passive {p_:.1f}, best constant {c_:.1f}, best dynamic {d_:.1f}: "
              f"dynamic headroom (dynamic - constant) / (dynamic - passive) = {head:.2%}; "
              f"a perfect damper of the slow surge ({b_:.1f}) would give at most "
              f"{ceiling:.1%}")
    print(f"wall time {time.perf_counter() - start:.0f} s for {len(rows)} episodes")


if __name__ == "__main__":
    main()
