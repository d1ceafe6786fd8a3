"""The paper's study and the layout sweep: `downwash optimise` and `downwash sweep`, in process.

A spec is a path to its TOML file or a dict of the same keys (numpy numbers and arrays
allowed). A dict's relative ``aircraft`` path is taken from the current folder (a file's, as on
the command line, from the file's folder). A sweep's dict is written beside its output folder,
as ``OUT.spec.toml``, so that the run can be repeated from the command line (the store keeps
the spec's and the model's text, which is what ``downwash merge`` reads).
"""

import json
import os
import sys
import tempfile

import numpy as np

from . import _core
from ._convert import cli, read_csv


def optimise(spec, out=None):
    """Runs the HQ and MLA study of ``spec`` (``downwash optimise SPEC --out OUT``) and returns
    the rows of its ``results.csv`` as a dict of numpy columns. Without ``out`` the outputs go
    to a temporary folder that is removed afterwards; with it, they stay there (figures, nets,
    ``binding.csv``, ``pareto.csv``, ``summary.json``) and ``out`` is refused if it holds files
    downwash did not write."""
    with tempfile.TemporaryDirectory(prefix="downwash-") as scratch:
        path = _spec_file(spec, scratch)
        folder = os.path.join(scratch, "out") if out is None else os.fspath(out)
        cli("optimise", path, "--out", folder)
        return read_csv(os.path.join(folder, "results.csv"))


def sweep(spec, out, backend=None, progress=True, resume=False, force=False, shard=None):
    """Runs a layout sweep (``downwash sweep SPEC --out OUT``) and returns its
    ``summary.json``. Results are written to ``out`` as the sweep goes: after a Ctrl-C (or any
    stop), ``resume=True`` goes on from the finished batches. ``backend`` is ``auto``, ``cpu``
    or ``gpu`` over the spec's ``backend`` (the spec's when not given); ``progress`` shows a bar
    per stage (tqdm's, in a notebook too, when tqdm is installed; a text bar on standard error
    otherwise); ``shard`` is ``"i/N"``."""
    out = os.fspath(out)
    path = _spec_file(spec, None, name=os.path.abspath(out).rstrip(os.sep) + ".spec.toml")
    argv = ["sweep", path, "--out", out]
    argv += ["--backend", backend] if backend is not None else []
    argv += (["--resume"] if resume else []) + (["--force"] if force else [])
    argv += ["--shard", shard] if shard is not None else []
    bar = _bar() if progress else None
    try:
        cli(*argv, progress=bar)
    finally:
        if bar is not None:
            bar("finish", "", 0)
    with open(os.path.join(out, "summary.json")) as handle:
        return json.load(handle)


def _spec_file(spec, folder, name=None):
    """The path of ``spec``: itself, or a dict written as TOML to ``name`` (into ``folder`` by
    default)."""
    if isinstance(spec, (str, os.PathLike)):
        return os.fspath(spec)
    if not isinstance(spec, dict):
        raise TypeError(f"a spec is a path or a dict, not {type(spec).__name__}")
    spec = dict(spec)
    if isinstance(spec.get("aircraft"), (str, os.PathLike)):
        spec["aircraft"] = os.path.abspath(os.fspath(spec["aircraft"]))
    path = name or os.path.join(folder, "spec.toml")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    text = _core.toml_from_json(json.dumps(spec, default=_plain))
    with open(path, "w") as handle:
        handle.write(text)
    return path


def _plain(value):
    """numpy's numbers and arrays as JSON's."""
    if isinstance(value, (np.ndarray, np.generic)):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not a spec value")


def _bar():
    """A progress callback for `_core.run`: tqdm's bar (``tqdm.auto`` picks the notebook
    widget) if tqdm is there, a text bar on standard error if not."""
    try:
        from tqdm.auto import tqdm
    except ImportError:
        tqdm = None
    state = {"bar": None, "stage": "", "done": 0, "total": 0}

    def close():
        if state["bar"] is not None:
            state["bar"].close()
            state["bar"] = None
        elif state["total"]:
            sys.stderr.write("\n")
            state["total"] = 0

    def report(event, stage, count):
        if event == "start":
            close()
            state.update(stage=stage, done=0, total=count)
            if tqdm is not None:
                state["bar"] = tqdm(total=count, desc=stage, unit="region")
        elif event == "advance":
            state["done"] += count
            if state["bar"] is not None:
                state["bar"].update(count)
            elif state["total"]:
                filled = int(30 * state["done"] / state["total"])
                sys.stderr.write(
                    f"\r{state['stage']:>14} [{'=' * filled}{' ' * (30 - filled)}] "
                    f"{state['done']}/{state['total']} regions"
                )
                sys.stderr.flush()
        else:
            close()

    return report
