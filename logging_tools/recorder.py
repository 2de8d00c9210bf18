"""Recording every step of an environment to MCAP: :class:`McapRecorder`.

One file per episode (per sub-environment in a vector env): the file opens at ``reset()``
and is finished when the episode terminates or is truncated, at the next ``reset()``, at
``close()``, when ``step()`` raises, on SIGTERM and at interpreter exit. A process killed
with SIGKILL leaves a file whose last ``flush_interval`` simulated seconds are missing at
most; ``tlp recover`` salvages it (:mod:`logging_tools.salvage`).

The wrapper keeps the episode lifecycle and turns each step into the fields of a
``Step`` message (:func:`~logging_tools.fields.step_fields`, from the environment's public
telemetry); the open file is :class:`~logging_tools.episode_file.EpisodeFile` (``mcap``'s
writer), the process-wide finishing on SIGTERM and at exit :mod:`logging_tools.signals`.
See ``docs/telemetry.md`` for the topics, schemas and metadata.
"""

from __future__ import annotations

import datetime as _dt
import itertools
import os
import re
import time
import weakref
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import gymnasium as gym

from tlp_env.base.paths import check_file_name
from tlp_env.base.validation import check_choice, check_name, check_real

from . import signals
from .episode_file import EpisodeFile
from .fields import (
    StepEncoder,
    dumps_json,
    json_safe,
    package_versions,
    step_fields,
    step_message,
)
from .signals import CRITICAL
from .topics import FILE_FORMAT_VERSION, METADATA_EPISODE, METADATA_EPISODE_END

__all__ = ["DEFAULT_FLUSH_INTERVAL", "McapRecorder", "check_recording_name", "json_safe",
           "make_recording_vec_env", "package_versions", "record_episode", "step_fields"]

_COMPRESSION = ("zstd", "lz4", "none")
#: The telemetry keys of ``tendon_arrays()``, in its order.
_TENDON_KEYS = ("tendon_x", "tendon_y", "tendon_velocity")
#: Simulated time between flushes by default [s]: a SIGKILL loses at most this much (5 of
#: a 600-step episode at 1 s steps, within issue 22's 99 %); a flush ends a chunk, whose
#: writing by ``mcap``'s writer costs about as much as the rest of a step's recording, so
#: a flush every step (1 s) costs about +177 % of a 1 s physics step, 5 s about +141 %.
DEFAULT_FLUSH_INTERVAL = 5.0
_instance_counter = itertools.count()


def check_recording_name(name: Any, flag: str = "name") -> str:
    """``name`` if it is a plain file name (:func:`~tlp_env.base.paths.check_file_name`)
    without control characters (a newline, a NUL, an escape sequence would garble a terminal
    or a listing; :func:`~tlp_env.base.validation.check_name`), else a ValueError naming
    ``flag``."""
    return check_name(flag, check_file_name(name, flag))


# ============================================================================ the wrapper
class McapRecorder(gym.Wrapper):
    """Record every step of an environment to MCAP, one file per episode.

    Each file holds the state after ``reset()`` (step 0) and after every ``step()`` on the
    topics of :data:`~logging_tools.topics.TOPICS`, from the environment's public telemetry
    (``telemetry_scalars()`` and ``tendon_arrays()`` where it has them, as ``TLPEnv`` does,
    else ``telemetry()``), and metadata enough to re-simulate the episode
    (``docs/telemetry.md``, "Metadata").

    Wrap the environment directly (inside any wrapper that changes actions), so that the
    recorded actions are the ones the environment receives.

    Parameters
    ----------
    env : gymnasium.Env
        The environment; ``env.unwrapped`` should provide ``telemetry()`` and
        ``episode_metadata()`` (as ``tlp_env.env.TLPEnv`` does).
    path : str or Path
        A directory (created if needed; one file per episode, named
        ``{name}-ep{episode:05d}.mcap``) or a ``.mcap`` file (the first episode; later
        episodes go to ``{stem}-ep{episode:05d}.mcap`` beside it).
    flush_interval : float
        Simulated time [s] between flushes (each ends an MCAP chunk; default
        :data:`DEFAULT_FLUSH_INTERVAL`): a SIGKILL loses at most this much; ``0`` flushes
        every step.
    compression : {"none", "lz4", "zstd"}
        Chunk compression (default ``none``: the doubles of a step barely compress; sizes
        in ``docs/telemetry.md``, "Cost and size").
    chunk_size : int
        Largest uncompressed chunk [bytes] between flushes.
    scene_interval : float
        Simulated time [s] between ``SceneUpdate`` messages (Foxglove's 3D geometry): one
        after reset, then every ``scene_interval`` and one of the last step; ``0``: every
        step (a SceneUpdate is about as big as the other three messages together).
    water_points : int
        Points of the water-surface line in the scene (``0``: no water line).
    water_half_width : float
        Half-length [m] of the water-surface line, centred on the anchor.
    fsync : bool
        ``os.fsync`` after each flush (also survives a power cut; slower).
    name : str, optional
        File-name prefix in a directory (default: env id, UTC time, process and recorder
        number): a file name, not a path (a separator, ``..``, an absolute path, a control
        character, an empty name or one over 255 bytes is a ValueError).
    sub_env : int, optional
        Index of this environment in a vector environment (metadata and file names).
    handle_sigterm : bool
        Finish open files on SIGTERM, then die of it as before (main thread only).
    overwrite : bool
        Replace an existing file of the same name (its name is unlinked first: a link there
        is removed, never written through). Without it an existing file, or another
        recorder writing that name, is a :class:`~tlp_env.base.files.WriteError`.

    Raises
    ------
    tlp_env.base.files.WriteError
        From ``reset()`` or ``step()``: the file exists (without ``overwrite``), or a write
        failed (full disk, file-size limit); its one line names the file and, for a file
        already started, how ``tlp recover`` salvages it.
    """

    def __init__(self, env: gym.Env, path: str | os.PathLike[str], *,
                 flush_interval: float = DEFAULT_FLUSH_INTERVAL, compression: str = "none",
                 chunk_size: int = 256 * 1024, scene_interval: float = 10.0,
                 water_points: int = 41,
                 water_half_width: float = 200.0, fsync: bool = False,
                 name: str | None = None, sub_env: int | None = None,
                 handle_sigterm: bool = True, overwrite: bool = False) -> None:
        super().__init__(env)
        if not (isinstance(chunk_size, int) and chunk_size > 0):
            raise ValueError(f"chunk_size must be a positive number of bytes, got {chunk_size!r}")
        self._options = {
            "flush_interval": check_real("flush_interval", flush_interval, ge=0.0, unit="s"),
            "compression": check_choice("compression", compression, _COMPRESSION),
            "chunk_size": chunk_size,
            "scene_interval": check_real("scene_interval", scene_interval, ge=0.0, unit="s"),
            "water_points": int(water_points), "water_half_width": float(water_half_width),
            "fsync": bool(fsync),
        }
        self._overwrite = bool(overwrite)
        self._target = Path(path)
        self._single_file = self._target.suffix == ".mcap"
        instance = next(_instance_counter)
        self.sub_env = sub_env
        if name is not None:
            check_recording_name(name)
        else:
            env_id = getattr(getattr(env, "spec", None), "id", None) or type(env.unwrapped).__name__
            slug = re.sub(r"[^A-Za-z0-9._-]+", "_", env_id).strip("_")
            stamp = _dt.datetime.now(_dt.UTC).strftime("%Y%m%dT%H%M%S")
            who = f"env{sub_env}" if sub_env is not None else f"r{instance}"
            name = f"{slug}-{stamp}-p{os.getpid()}-{who}"
        self._name = name
        self._handle_sigterm = handle_sigterm
        self._file: EpisodeFile | None = None
        self._episode = -1
        self._step = 0
        self._episode_reward = 0.0
        self._episode_cost = 0.0
        self._last: tuple[Any, ...] = (None, False, False, "")  # time, end flags, failure
        self._base: Any = env.unwrapped
        self._scalar_keys: tuple[str, ...] | None = None
        self._encoder: StepEncoder | None = None
        self._action_space = env.action_space
        self._observation_space = env.observation_space
        self._wall_start = 0.0
        self._warned_no_file = False
        #: Paths of every file this recorder has opened, in order.
        self.paths: list[Path] = []
        #: The ``tlp_env.episode_end`` record of the last finished file (None before).
        self.last_end: dict[str, Any] | None = None

    # ------------------------------------------------------------------ public
    @property
    def current_path(self) -> Path | None:
        """The file being written, or ``None`` between episodes."""
        return self._file.path if self._file is not None else None

    @property
    def episode(self) -> int:
        """Index of the current (or last) episode, -1 before the first reset."""
        return self._episode

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        """Reset the environment, finish the previous file and start the next one."""
        self._finish(closed_by="reset")
        obs, info = self.env.reset(seed=seed, options=options)
        self.begin(obs, info, seed=seed, options=options)
        return obs, info

    def begin(self, obs: Any, info: dict[str, Any], *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> None:
        """Start the file of the episode that ``self.env.reset(seed=seed, options=options)``
        (called by the caller, not through the recorder) has just begun, with its ``obs``
        and ``info`` as step 0: for a caller that checks the reset state before any file
        exists (``tlp run``). The file is the same as after :meth:`reset`."""
        self._finish(closed_by="reset")
        self._episode += 1
        self._step = 0
        self._episode_reward = 0.0
        self._episode_cost = 0.0
        self._wall_start = time.perf_counter()
        with CRITICAL:
            self._open(seed, options)
            self._write_step(None, obs, 0.0, False, False, info, force_flush=True)

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """Step the environment and record the step; finish the file at the episode end."""
        if self._file is None:
            if not self._warned_no_file:
                self._warned_no_file = True
                gym.logger.warn("McapRecorder: step() outside an episode (call reset() first); "
                                "the step is not recorded")
            return self.env.step(action)
        try:
            obs, reward, terminated, truncated, info = self.env.step(action)
        except BaseException as exc:
            self._finish(closed_by=f"exception in step(): {type(exc).__name__}: {exc}")
            raise
        self._step += 1
        self._episode_reward += float(reward)
        critical = CRITICAL  # SIGTERM waits until the step is written ("with CRITICAL:",
        critical.depth += 1  # inline: it runs every step)
        try:
            self._write_step(action, obs, reward, terminated, truncated, info)
            if terminated or truncated:
                self._finish(closed_by="terminated" if terminated else "truncated")
        finally:
            critical.depth -= 1
            if not critical.depth and critical.pending:
                critical.run_pending()
        return obs, reward, terminated, truncated, info

    def close(self) -> None:
        """Finish the open file, then close the environment."""
        self._finish(closed_by="close")
        super().close()

    def finish_file(self, *, closed_by: str = "close") -> None:
        """Finish the open file now (as at the episode end), without closing the
        environment; ``closed_by`` goes into the ``tlp_env.episode_end`` record. Used on
        SIGTERM and at exit (:mod:`logging_tools.signals`)."""
        self._finish(closed_by=closed_by)

    # ------------------------------------------------------------------ internals
    def _next_path(self) -> Path:
        if self._single_file:
            self._target.parent.mkdir(parents=True, exist_ok=True)
            if self._episode == 0:
                return self._target
            return self._target.with_name(f"{self._target.stem}-ep{self._episode:05d}.mcap")
        self._target.mkdir(parents=True, exist_ok=True)
        return self._target / f"{self._name}-ep{self._episode:05d}.mcap"

    def _episode_metadata(self, seed: int | None, options: Any) -> dict[str, Any]:
        base = self.env.unwrapped
        getter: Callable[[], dict[str, Any]] | None = getattr(base, "episode_metadata", None)
        meta: dict[str, Any] = dict(getter()) if callable(getter) else {}
        spec = getattr(self.env, "spec", None) or getattr(base, "spec", None)
        if spec is not None:
            meta.setdefault("env_id", spec.id)
            meta.setdefault("env_kwargs", dict(spec.kwargs))
            meta.setdefault("max_episode_steps", spec.max_episode_steps)
        meta.setdefault("env_id", None)
        meta.setdefault("env_kwargs", {})
        meta.setdefault("seed", seed)
        meta["env_entry_point"] = f"{type(base).__module__}:{type(base).__qualname__}"
        meta["reset_seed"] = seed
        meta["reset_options"] = options
        meta["episode"] = self._episode
        meta["sub_env"] = self.sub_env
        meta["action_space"] = repr(self.env.action_space)
        meta["observation_space"] = repr(self.env.observation_space)
        space = self.env.action_space
        if isinstance(space, gym.spaces.Box):
            meta["action_shape"] = list(space.shape)
            meta["action_dtype"] = str(space.dtype)
        meta["file_format_version"] = FILE_FORMAT_VERSION
        meta["versions"] = package_versions()
        meta["recorder"] = self._options
        meta["created_utc"] = _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
        return meta

    def _open(self, seed: int | None, options: Any) -> None:
        meta = self._episode_metadata(seed, options)
        path = self._next_path()
        o = self._options
        file = EpisodeFile(
            path, compression=o["compression"], chunk_size=o["chunk_size"],
            flush_interval=o["flush_interval"], fsync=o["fsync"],
            scene_interval=o["scene_interval"], config=meta.get("config"),
            sea_state=meta.get("sea_state"), water_points=o["water_points"],
            water_half_width=o["water_half_width"], overwrite=self._overwrite)
        self._file = file
        self.paths.append(path)
        weakref.finalize(self, file.finish)  # a recorder dropped without close()
        if self._handle_sigterm:
            signals.install_sigterm_handler()
        signals.register(self)
        self._last = (None, False, False, "")
        base = self._base = self.env.unwrapped
        self._action_space = self.env.action_space
        self._observation_space = self.env.observation_space
        keys = getattr(base, "TELEMETRY_SCALARS", None)
        self._scalar_keys = tuple(keys) if keys is not None and all(
            callable(getattr(base, m, None)) for m in ("telemetry_scalars", "tendon_arrays")) \
            else None
        self._encoder = None if self._scalar_keys is None else StepEncoder(
            self._scalar_keys, _TENDON_KEYS)
        self._guard(lambda: file.add_metadata(
            METADATA_EPISODE, {k: dumps_json(v) for k, v in meta.items()}))

    def _telemetry(self) -> Mapping[str, Any]:
        """The environment's telemetry now: ``telemetry_scalars()`` by
        ``TELEMETRY_SCALARS`` and ``tendon_arrays()`` where it has them (the same values as
        ``telemetry()``, without building its copies), else ``telemetry()``."""
        keys = self._scalar_keys
        base = self._base
        if keys is None:
            return base.telemetry()
        tel = dict(zip(keys, base.telemetry_scalars(), strict=True))
        tel.update(zip(_TENDON_KEYS, base.tendon_arrays(), strict=True))
        return tel

    def _guard(self, write: Callable[[], None]) -> None:
        """Run ``write``; after a failed write (a WriteError) drop the file."""
        try:
            write()
        except OSError:
            self._drop_file()
            raise

    def _drop_file(self) -> None:
        """Close the file as it is and forget it (after a failed write), so that nothing
        tries to finish it again; what was written stays for ``tlp recover``."""
        if self._file is not None:
            self._file.abandon()
        self._file = None
        signals.unregister(self)

    def _write_step(self, action: Any, obs: Any, reward: Any, terminated: Any,
                    truncated: Any, info: dict[str, Any], force_flush: bool = False) -> None:
        """Record one step (and flush when due)."""
        f = self._file
        assert f is not None
        step = self._step
        encoder = self._encoder
        if encoder is not None:  # (every step of a TLPEnv: no telemetry dict built)
            base = self._base
            data, fields = encoder.encode(
                base.telemetry_scalars(), step=step, episode=self._episode, action=action,
                observation=obs, reward=reward, terminated=terminated, truncated=truncated,
                info=info, action_space=self._action_space,
                observation_space=self._observation_space)
            tendon = (*base.tendon_arrays(), None)
        else:
            tel = self._telemetry()
            fields = step_fields(tel, step=step, episode=self._episode, action=action,
                                 observation=obs, reward=reward, terminated=terminated,
                                 truncated=truncated, info=info,
                                 action_space=self._action_space,
                                 observation_space=self._observation_space)
            data = step_message(fields).SerializeToString()
            tendon = tuple(map(tel.get, (*_TENDON_KEYS, "tendon_tension")))
        t = fields["time"]
        get = fields.get
        try:
            f.write_step(step, t, data, *tendon, get("surge", 0.0), get("setdown", 0.0),
                         get("pitch", 0.0), force_flush)
        except OSError:
            self._drop_file()
            raise
        self._episode_cost += fields.get("cost", 0.0)
        self._last = (t, terminated, truncated, fields["failure"])

    def _current_shape(self) -> tuple[Any, ...] | None:
        """``(t, tendon x, tendon y)`` of the environment now (for the scene at the end)."""
        try:
            tel = self._telemetry()
            return float(tel["time"]), tel.get("tendon_x", ()), tel.get("tendon_y", ())
        except Exception:  # no scene rather than no file
            return None

    def _finish(self, *, closed_by: str) -> None:
        f = self._file
        if f is None:
            return
        self._file = None
        signals.unregister(self)
        try:
            time_end, terminated, truncated, failure = self._last
            end = {
                "steps": f.steps, "time_end": time_end, "terminated": bool(terminated),
                "truncated": bool(truncated), "failure": failure,
                "reward_total": self._episode_reward, "cost_total": self._episode_cost,
                "closed_by": closed_by, "wall_time": time.perf_counter() - self._wall_start,
            }
            f.end_scene(time_end, self._current_shape)
            self.last_end = end
            f.add_metadata(METADATA_EPISODE_END, {k: dumps_json(v) for k, v in end.items()})
            f.finish()
        except OSError:
            f.abandon()
            raise


def record_episode(env: gym.Env, path: str | os.PathLike[str], act: Any, obs: Any,
                   info: dict[str, Any], *, seed: int | None = None,
                   options: dict[str, Any] | None = None, max_steps: int | None = None,
                   until: float | None = None, **recorder_kwargs: Any
                   ) -> tuple[Any, dict[str, Any], dict[str, Any]]:
    """Record the episode that ``env.reset(seed=seed, options=options)`` has just begun (the
    caller reset it, e.g. to check the reset state first) to the file ``path``, stepping it
    with :func:`tlp_env.env.episode.run_policy` (``act``, ``max_steps``, ``until``) while
    collecting the response's telemetry columns; the file is finished at the end.

    :param env: the environment (a :class:`~tlp_env.env.TLPEnv` or a wrapper of one).
    :param path: the ``.mcap`` file (``recorder_kwargs``: those of :class:`McapRecorder`).
    :param act: the actions (:func:`tlp_env.env.episode.zero_actions`, ...).
    :param obs: what the reset returned, with ``info``.
    :return: the :class:`~tlp_env.env.episode.EpisodeRun`, the columns of
        :func:`tlp_env.env.episode.telemetry_statistics` (the recorded values, step 0
        included) and the file's ``tlp_env.episode_end`` record.
    :raises tlp_env.base.files.WriteError: a write failed (what was streamed stays, for
        ``tlp recover``).
    """
    from tlp_env.env.episode import TelemetryColumns, run_policy

    recorder = McapRecorder(env, path, **recorder_kwargs)
    columns = TelemetryColumns(env)
    try:
        recorder.begin(obs, info, seed=seed, options=options)
        columns.add()  # the reset state, step 0 of the recording
        run = run_policy(recorder, act, obs, max_steps=max_steps, until=until,
                         on_step=columns.add)
    finally:
        recorder.close()
    return run, columns.arrays(), dict(recorder.last_end or {})


# ============================================================================ vector envs
def make_recording_vec_env(env_id: str, num_envs: int, path: str | os.PathLike[str], *,
                           vectorization_mode: str = "sync",
                           recorder_kwargs: dict[str, Any] | None = None,
                           vector_kwargs: dict[str, Any] | None = None,
                           **env_kwargs: Any) -> gym.vector.VectorEnv:
    """A Gymnasium vector environment whose every sub-environment records its episodes:
    each is wrapped in a :class:`McapRecorder` writing to the directory ``path`` with
    ``sub_env`` set to its index (with stable-baselines3: ``make_vec_env(env_id, n_envs,
    wrapper_class=McapRecorder, wrapper_kwargs={"path": path})``).

    Parameters
    ----------
    env_id : str
        Registered environment id, e.g. ``"tlp_env/StationKeeping-v0"``.
    num_envs : int
        Number of sub-environments.
    path : str or Path
        Directory of the recordings.
    vectorization_mode : {"sync", "async"}
        ``SyncVectorEnv`` or ``AsyncVectorEnv`` (sub-processes).
    recorder_kwargs : dict, optional
        Keyword arguments of :class:`McapRecorder`.
    vector_kwargs : dict, optional
        Keyword arguments of the vector environment class.
    **env_kwargs
        Passed to ``gymnasium.make``.
    """
    if vectorization_mode not in ("sync", "async"):
        raise ValueError(f"vectorization_mode must be 'sync' or 'async', got "
                         f"{vectorization_mode!r}")
    rkw = dict(recorder_kwargs or {})
    directory = Path(path)
    if directory.suffix == ".mcap":
        raise ValueError("make_recording_vec_env needs a directory, not a .mcap file")

    def factory(index: int) -> Callable[[], gym.Env]:
        def make() -> gym.Env:
            return McapRecorder(gym.make(env_id, **env_kwargs), directory, sub_env=index,
                                **rkw)
        return make

    fns = [factory(i) for i in range(num_envs)]
    cls = gym.vector.SyncVectorEnv if vectorization_mode == "sync" else gym.vector.AsyncVectorEnv
    return cls(fns, **(vector_kwargs or {}))
