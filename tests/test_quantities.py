"""The table of named quantities is the one source of the simulation's response, the
environment's telemetry, ``info`` and observation, and of the documentation tables."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
import pytest

from tlp_env import SeaState, presets, simulate
from tlp_env.model.build import build_model
from tlp_env.model.model import Actuator
from tlp_env.physics import layout as lay
from tlp_env.physics import quantities
from tlp_env.physics.quantities import INDEX, QUANTITIES, SOURCES, read_state

ROOT = Path(__file__).resolve().parent.parent
SEA = SeaState(hs=9.0, current_tidal=1.0, seed=1)


@pytest.fixture(scope="module")
def state():
    model = build_model(presets.quarter_issc(), SEA, sync_dt=1.0,
                        actuator=Actuator(stroke_min=-3.0, stroke_max=3.0, rate_max=0.2,
                                          time_constant=2.0))
    st = model.new_state("static")
    st.command_stroke(0.5)
    st.step(300)
    return st


def test_read_state_reads_each_source_from_its_slot(state):
    """Every row is read from the slot its Source names (a reference written here from the
    layout, independently of read_state's dispatch)."""
    n, z, zv, st, dg, fp = state.model.n, state.z, state.zv, state.st, state.dg, state.model.fp
    expected = {
        "time": st[lay.ST_TIME], "surge": z[n - 1], "surge_velocity": zv[n - 1],
        "pitch": z[n], "pitch_rate": zv[n], "setdown": fp[lay.FP_LENGTH] - dg[lay.DG_L],
        "tension_top": dg[lay.DG_T_TOP], "tension_bottom": dg[lay.DG_T_BOTTOM],
        "tension_min": dg[lay.DG_V_MIN], "wave_elevation": dg[lay.DG_ETA],
        "current_hull": dg[lay.DG_CURRENT_HULL], "flow_hull": dg[lay.DG_U_HULL],
        "hull_force": dg[lay.DG_F_HULL], "stroke": st[lay.ST_STROKE],
        "stroke_command": st[lay.ST_STROKE_CMD], "stroke_rate": st[lay.ST_STROKE_RATE],
        "keel_dry": float(dg[lay.DG_KEEL_DRY] > 0.5),
        "deck_wet": float(dg[lay.DG_DECK_WET] > 0.5), "energy": dg[lay.DG_ENERGY],
        "wind_speed": dg[lay.DG_WIND_SPEED], "wind_force": dg[lay.DG_WIND_FORCE],
        "current_surface": dg[lay.DG_CURRENT_SURFACE], "drift_force": dg[lay.DG_DRIFT_FORCE],
    }
    assert set(expected) == set(INDEX), "a quantity was added: add its reference here"
    values = state.quantities()
    for name, value in expected.items():
        assert values[INDEX[name]] == value, name
    assert state.stroke != 0.0 and values[INDEX["stroke"]] == state.stroke
    assert values[INDEX["current_hull"]] == state.model.current_hull  # steady current


def test_read_state_selection_and_offset(state):
    """A selection of rows (the environment's telemetry) lands at the given offset."""
    rows = [INDEX["tension_top"], INDEX["surge"]]
    out = np.full(5, -1.0)
    read_state(state.z, state.zv, state.st, state.dg, state.model.fp, state.model.n,
               np.ascontiguousarray(SOURCES[rows]), out, 2)
    full = state.quantities()
    assert out[0] == out[1] == -1.0 and out[4] == -1.0
    assert out[2] == full[INDEX["tension_top"]] and out[3] == full[INDEX["surge"]]


def test_table_is_consistent():
    names = [q.name for q in QUANTITIES]
    assert names[0] == "time" and len(set(names)) == len(names)
    for q in QUANTITIES:
        assert q.unit and q.description and q.kind in ("float", "bool")
    fields = [q.field for q in QUANTITIES if q.field is not None]
    assert len(fields) == len(set(fields))
    assert SOURCES.shape == (len(QUANTITIES), 3) and not SOURCES.flags.writeable


def test_response_carries_every_quantity_with_units():
    res = simulate(presets.quarter_issc(), SEA, 30.0)
    for q in QUANTITIES:
        arr = getattr(res, q.name)
        assert arr.shape == res.time.shape, q.name
        assert np.array_equal(arr, res.series[q.name])
    with pytest.raises(AttributeError, match="no attribute 'nonsense'"):
        _ = res.nonsense
    assert "tension_top : ndarray" in (type(res).__doc__ or "")
    pytest.importorskip("xarray")
    ds = res.to_xarray()
    for q in quantities.RESPONSE:
        if q.name != "time":
            assert ds[q.name].attrs["units"] == q.unit


def test_environment_reads_the_table():
    gym = pytest.importorskip("gymnasium")
    import tlp_env  # noqa: F401
    from tlp_env.env import CONTROL_KEYS, OBSERVATION, TLPEnv

    env = gym.make("tlp_env/StationKeeping-v0")
    obs, info = env.reset(seed=3)
    obs, _, _, _, info = env.step(np.array([0.7], dtype=np.float32))
    base = env.unwrapped
    assert TLPEnv.TELEMETRY_SCALARS == (*(q.name for q in quantities.TELEMETRY), *CONTROL_KEYS)
    tel = base.telemetry()
    snap = base.sim_state.snapshot()
    for q in quantities.TELEMETRY:
        assert tel[q.name] == snap[q.name], q.name
    for q in QUANTITIES:
        if q.info:
            assert info[q.name] == snap[q.name], q.name
    # the observation: (value - offset) / scale of the named quantities
    values = base.sim_state.quantities()
    t0 = base.config.tension_top_still
    expected_surge = values[INDEX["surge"]] / base.watch_circle
    names = [e.name for e in OBSERVATION]
    assert obs[names.index("surge")] == np.float32(expected_surge)
    assert obs[names.index("tension_top")] == np.float32((values[INDEX["tension_top"]] - t0) / t0)
    assert obs.shape == (len(OBSERVATION),)


def test_observation_table_is_stated_once():
    """The class docstring and docs/env.md show the table made from OBSERVATION."""
    pytest.importorskip("gymnasium")
    from tlp_env.env import TLPEnv
    from tlp_env.env.observation import OBSERVATION, OBSERVATION_V1, markdown_table

    table = markdown_table()
    assert all(line in (TLPEnv.__doc__ or "") for line in table.splitlines())
    docs = (ROOT / "docs" / "env.md").read_text()
    assert table in docs, "docs/env.md: paste tlp_env.env.observation.markdown_table()"
    assert markdown_table(OBSERVATION_V1) in docs, \
        "docs/env.md (v1): paste markdown_table(OBSERVATION_V1)"
    rows = re.findall(r"^\| (\d+) \|", table, flags=re.M)
    assert [int(r) for r in rows] == list(range(len(OBSERVATION)))


@pytest.mark.parametrize("bad", [None, "0.5", 0.5j, {"a": 1}, np.array([0.5], dtype=object),
                                 np.array([1j]), [0.1, 0.2], np.array([True]), True])
def test_env_refuses_actions_that_are_not_one_real_number(bad):
    gym = pytest.importorskip("gymnasium")
    import tlp_env  # noqa: F401

    env = gym.make("tlp_env/StationKeeping-v0", disable_env_checker=True).unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be"):
        env.step(bad)


@pytest.mark.parametrize("good", [0.5, np.float64(0.5), [0.5], np.array([[0.5]]),
                                  np.array([0.5], dtype=np.float32), 1])
def test_env_accepts_real_numbers(good):
    gym = pytest.importorskip("gymnasium")
    import tlp_env  # noqa: F401

    env = gym.make("tlp_env/StationKeeping-v0", disable_env_checker=True).unwrapped
    env.reset(seed=0)
    env.step(good)
    assert env.telemetry()["action"] == float(np.asarray(good).reshape(-1)[0])


def test_human_render_mode_degrades_headless(monkeypatch):
    """Without a display "human" warns once and keeps the frames in memory; gymnasium's
    check_env with its defaults (which builds a "human" env) passes."""
    gym = pytest.importorskip("gymnasium")
    pytest.importorskip("rerun")
    from gymnasium.utils.env_checker import check_env

    import tlp_env  # noqa: F401
    from tlp_env.env.render import HeadlessViewerWarning

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.warns(HeadlessViewerWarning, match="no display"):
        env = gym.make("tlp_env/Passive-v0", render_mode="human")
    env.reset(seed=0)
    env.step(env.action_space.sample())
    env.close()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HeadlessViewerWarning)
        check_env(gym.make("tlp_env/StationKeeping-v0").unwrapped)


def test_simulate_refuses_runs_too_large_up_front():
    cfg = presets.quarter_issc()
    with pytest.raises(ValueError, match=r"GiB of memory; the limit is 4 GiB"):
        simulate(cfg, SeaState(), 1e9)
    with pytest.raises(ValueError, match=r"output_dt"):
        simulate(cfg, SeaState(), 100.0, output_dt=1e-300)
    with pytest.raises(ValueError, match=r"time steps; the limit"):
        simulate(cfg.replace(**{"numerics.dt": 1e-12}), SeaState(), 1200.0)
    with pytest.raises(ValueError, match=r"^the stable time step of these inputs is 3.\d+e-30 s"):
        simulate(cfg.replace(**{"hydro.cd": 1e30}), SeaState(hs=5.0), 100.0)
    with pytest.raises(ValueError, match=r"^duration must be > 0 s, got True"):
        simulate(cfg, SeaState(), True)
    assert simulate(cfg, SeaState(), np.int64(2)).time[-1] == 2.0


def test_no_equilibrium_is_a_value_error_naming_the_cause():
    from tlp_env import EquilibriumError

    with pytest.raises(EquilibriumError, match="beyond what the platform can hold"):
        simulate(presets.quarter_issc(), SeaState(current_tidal=50.0), 10.0)
    with pytest.raises(ValueError, match="beyond what the platform can hold"):
        simulate(presets.quarter_issc().replace(**{"hydro.cd": 1e300}),
                 SeaState(current_tidal=1.0), 10.0)


def test_env_refuses_a_time_step_that_would_stall_a_control_step():
    gym = pytest.importorskip("gymnasium")
    import tlp_env  # noqa: F401

    cfg = presets.quarter_issc().replace(**{"numerics.dt": 1e-7})
    env = gym.make("tlp_env/StationKeeping-v0", config=cfg, disable_env_checker=True)
    with pytest.raises(ValueError, match=r"physics steps of .* the limit is"):
        env.reset(seed=0)


def test_integrate_takes_the_grouped_arrays_in_order():
    """``integrate``'s parameters are the fields of StateArrays, ModelArrays and Output in
    order (the Python side passes ``*state, *model, ..., *output``)."""
    import inspect

    from tlp_env.physics import kernels
    from tlp_env.physics.arrays import ModelArrays, Output, StateArrays

    names = list(inspect.signature(kernels.integrate.py_func).parameters)
    n_state, n_model = len(StateArrays._fields), len(ModelArrays._fields)
    assert names[:n_state] == list(StateArrays._fields)
    assert names[n_state:n_state + n_model] == list(ModelArrays._fields)
    assert names[n_state + n_model:] == ["n_steps", "out_every", *Output._fields, "row0",
                                         "with_energy"]


def test_every_model_shares_one_compiled_integrate():
    """v0, v1 (gusts, varying current, wave drift, tensioner) and the paper's presets pass
    ``integrate`` arguments of one numba type each: one compile serves them all (a
    read-only knots array once made v1 compile a second ``integrate``, seconds to tens of
    seconds of JIT)."""
    import gymnasium as gym
    import numba

    import tlp_env  # noqa: F401  (registers the environments)

    def arg_types(state):
        return tuple(numba.typeof(a) for a in state._kernel_args())

    types = {}
    varying = 0
    for env_id in ("tlp_env/Passive-v0", "tlp_env/StationKeeping-v0",
                   "tlp_env/Passive-v1", "tlp_env/StationKeeping-v1"):
        env = gym.make(env_id)
        for seed in (3, 5):  # v1: seed 3 draws a varying current, seed 5 a steady one
            env.reset(seed=seed)
            env.step(env.action_space.sample())
            state = env.unwrapped.sim_state
            varying += state.model.current_variation is not None
            types[env_id, seed] = arg_types(state)
        env.close()
    assert varying >= 2  # both v1 environments drew an episode with a varying current
    for name in ("quarter_issc", "tall_tlp", "light_hull"):
        cfg = presets.by_name(name)
        types[name] = arg_types(build_model(cfg, SeaState(hs=3.0)).new_state("static"))
    reference = types["tlp_env/Passive-v0", 3]
    for key, value in types.items():
        assert len(value) == len(reference), key
        differing = [(i, a, b) for i, (a, b) in enumerate(zip(reference, value, strict=True))
                     if a != b]
        assert not differing, (key, differing)


def test_api_inputs_of_the_wrong_kind_are_value_errors_naming_them():
    """A dict for simulate's sea (AttributeError deep in the current code before), no modes,
    and an episode longer than the varying current's horizon (116 days)."""
    import gymnasium as gym

    import tlp_env

    with pytest.raises(ValueError, match=r"^sea must be a SeaState or None .*got dict"):
        simulate(presets.quarter_issc(), {"hs": 3.0}, 5.0)
    with pytest.raises(ValueError, match=r"^n_modes must be an int >= 1, got 0"):
        tlp_env.linear_modes(presets.quarter_issc(), n_modes=0)
    with pytest.raises(ValueError, match=r"^episode_seconds must be in \[control_dt"):
        gym.make("tlp_env/StationKeeping-v0", episode_seconds=1e300)
