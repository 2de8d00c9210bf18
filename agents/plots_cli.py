"""``python -m agents.plots``: the learning curves over training seeds and the scorecard as
figures (:func:`agents.plots.plot_learning_curves`, :func:`agents.plots.plot_scorecard`).

::

    python -m agents.plots curves RUN_DIR [RUN_DIR ...] --out curves.png
    python -m agents.plots scorecard CARD.json --out card.png

Every input and the output are checked before the work (the references of ``curves`` may
take minutes); a mistake ends in one line ``python -m agents.plots: error: ...`` and
status 2. Only ``--out`` is written (through :mod:`tlp_env.base.files`); an existing one
is refused without ``--force``.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import NoReturn

from tlp_env.base.files import refuse_input_as_output
from tlp_env.base.paths import check_output_file

__all__ = ["main"]

PROG = "python -m agents.plots"


class _Parser(argparse.ArgumentParser):
    """An argument parser whose mistakes are one line and status 2."""

    def error(self, message: str) -> NoReturn:
        raise _UsageError(message)


class _UsageError(Exception):
    pass


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog=PROG, description="Figures of agents' trainings and evaluations.")
    sub = p.add_subparsers(dest="figure", required=True, metavar="{curves,scorecard}")
    c = sub.add_parser(
        "curves", help="learning curves of several training runs (seeds)",
        description="Mean validation return per episode against environment steps of "
                    "tlp train runs, grouped by (algo, residual, lagrangian): per group the "
                    "mean over seeds with its 95 %% Student-t interval over seeds (no band "
                    "with one seed), each seed as a thin line; the references (passive and "
                    "the tuned controllers on the same validation episodes) as lines. "
                    "References: --references FILE, else those in the runs' run.json, "
                    "else computed (minutes; progress on stderr).")
    c.add_argument("runs", nargs="+", metavar="RUN_DIR", help="run directories of tlp train")
    c.add_argument("--out", required=True, metavar="FILE.png", help="the figure to write")
    how = c.add_mutually_exclusive_group()
    how.add_argument("--references", metavar="FILE",
                     help="JSON {name: mean return per validation episode} (or a run.json)")
    how.add_argument("--compute-references", action="store_true",
                     help="evaluate passive and the tuned controllers on the runs' "
                          "validation episodes now (ignores those in run.json)")
    how.add_argument("--no-references", action="store_true", help="draw no reference lines")
    c.add_argument("--workers", type=int, default=None, metavar="N",
                   help="processes for --compute-references (default: all cores)")
    c.add_argument("--title", default="", help="a line above the figure")
    c.add_argument("--force", action="store_true", help="overwrite an existing --out")
    s = sub.add_parser(
        "scorecard", help="the scorecard of tlp evaluate --json as a figure",
        description="Per regime, all episodes and site-weighted: the normalised score "
                    "(passive 0, top reference 1) of each policy with its paired stratified "
                    "bootstrap 95 %% interval; the paired difference from the best deployable "
                    "controller; the cost against its limit.")
    s.add_argument("card", metavar="CARD.json", help="the file of tlp evaluate --json")
    s.add_argument("--out", required=True, metavar="FILE.png", help="the figure to write")
    s.add_argument("--force", action="store_true", help="overwrite an existing --out")
    return p


def _check_out(out: str, force: bool, inputs: dict[str, str]) -> Path:
    """--out: a .png that can be written, not an input, not existing without --force."""
    if Path(out).suffix.lower() != ".png":
        raise ValueError(f"--out {out!r} must name a .png file")
    path = check_output_file(out, "--out", force=force)
    refuse_input_as_output(path, inputs)
    if importlib.util.find_spec("matplotlib") is None:
        raise ValueError("the figures need matplotlib: pip install 'tlp-env[viz]'")
    return path


def _curves(args: argparse.Namespace) -> None:
    from .learning_curve import curve_groups, read_references, read_run, reference_returns

    runs = [read_run(d) for d in args.runs]  # every run read and checked before the work
    groups = curve_groups(runs)
    inputs = {f"{r.path / name}": str(r.path / name) for r in runs
              for name in ("run.json", "eval/evaluations.npz")}
    if args.references:
        inputs["--references"] = args.references
    out = _check_out(args.out, args.force, inputs)
    references = None
    if args.no_references:
        references = {}
    elif args.references:
        references = read_references(args.references)
    elif args.compute_references or any(r.references is None for r in runs):
        from tlp_env.campaign.backends import check_worker_count, default_workers

        check_worker_count("--workers", args.workers)
        first = runs[0]
        print(f"{PROG}: evaluating passive and the controllers on the {first.episodes} "
              f"validation episodes of {first.env_id}", file=sys.stderr, flush=True)
        references = reference_returns(first.env_id, first.env_kwargs, first.episodes,
                                       progress=True, workers=args.workers or
                                       default_workers(), label=f"{PROG} curves")
    from .plots import plot_learning_curves

    plot_learning_curves(args.runs, references, out, title=args.title)
    for g in groups:
        band = ("" if g.low is None else
                f" (95 % t-interval {g.low[-1]:.1f} .. {g.high[-1]:.1f})")
        print(f"  {g.name}: {len(g.runs)} seed(s) {[r.seed for r in g.runs]}, at "
              f"{g.timesteps[-1]:,.0f} steps mean {g.mean[-1]:.1f}{band}")
    print(f"wrote {out}")


def _scorecard(args: argparse.Namespace) -> None:
    from .plots import plot_scorecard, read_card

    card = read_card(args.card)  # checked before --out is touched
    out = _check_out(args.out, args.force, {"CARD.json": args.card})
    plot_scorecard({"scorecard": card[0], "metadata": card[1]}, out)
    print(f"wrote {out}")


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``python -m agents.plots``; 0 on success, 2 for a mistake (one line on stderr),
    4 if the figure could not be written."""
    from tlp_env.base.files import WriteError

    try:
        args = _parser().parse_args(argv)
        (_curves if args.figure == "curves" else _scorecard)(args)
    except WriteError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 4
    except (_UsageError, ValueError) as exc:
        print(f"{PROG}: error: {str(exc).strip().splitlines()[0]}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
