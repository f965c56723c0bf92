"""Reproducing the paper's figures: ``pyfric reproduce`` and the notebooks' helpers.

Each notebook in the repository's ``reproduce/`` folder regenerates one
figure.  Inside a notebook:

* :func:`use_style` applies the one figure style of every notebook
  (:data:`STYLE`);
* :func:`save_figure` writes the figure as PNG and PDF into the directory
  named by the environment variable ``PYFRIC_FIGURE_DIR`` (set by
  ``pyfric reproduce``; unset under ``pytest --nbval``, so tests write
  nothing);
* :func:`claim` states one of the paper's claims with the paper's value and
  the reproduced one, :func:`below` formats a rounding-level error so that
  it reads the same on every build, and :func:`report` prints the claims
  as a table and asserts every one, so a notebook that stops reproducing
  the paper fails;
* :func:`draw_spring` and :func:`draw_dashpot` draw the Kelvin element in
  the schematics (Figs 1 and 2).

``pyfric reproduce`` (:func:`run`) executes the notebooks with nbclient,
several at once, collects every claim and prints (and writes into
``reproduce/README.md``) the table figure / claim / paper / reproduced /
pass.
"""

from __future__ import annotations

import json
import os
import re
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ._files import atomic_path

__all__ = ["Claim", "claim", "report", "below", "save_figure", "use_style", "STYLE",
           "draw_spring", "draw_dashpot", "run"]

_FIGURE_DIR_ENV = "PYFRIC_FIGURE_DIR"
_CLAIMS_FILE_ENV = "PYFRIC_CLAIMS_FILE"
_CLAIMS_FILE = "claims.jsonl"
_TABLE_BEGIN = "<!-- reproduction table: written by `pyfric reproduce` -->"
_TABLE_END = "<!-- end of reproduction table -->"

#: The figure style of every notebook (matplotlib rcParams): small single-
#: column figures, PNG and PDF saved at 200 dpi.
STYLE = {
    "figure.figsize": (4.8, 3.6),
    "figure.dpi": 100,
    "savefig.dpi": 200,
    "font.size": 10,
    "axes.labelsize": 11,
    "legend.fontsize": 8,
}


def use_style() -> None:
    """Apply :data:`STYLE` to matplotlib (call once, at the top of a notebook)."""
    import matplotlib.pyplot as plt

    plt.style.use(STYLE)


@dataclass(frozen=True)
class Claim:
    """One claim of the paper and whether the reproduction meets it."""

    figure: str
    claim: str
    paper: str
    reproduced: str
    passed: bool


def _figure_dir() -> Path | None:
    d = os.environ.get(_FIGURE_DIR_ENV)
    return Path(d) if d else None


def save_figure(fig, name: str) -> None:
    """Save a matplotlib figure as NAME.png and NAME.pdf under PYFRIC_FIGURE_DIR.

    Does nothing when the variable is unset (notebook run by nbval).
    """
    d = _figure_dir()
    if d is None:
        return
    d.mkdir(parents=True, exist_ok=True)
    for ext in ("png", "pdf"):
        with atomic_path(d / f"{name}.{ext}") as tmp:
            fig.savefig(tmp, format=ext, dpi=200, bbox_inches="tight")


def below(x, tol) -> str:
    """A rounding-level error as ``"< tol"`` (the same on every build), else its value.

    >>> below(3e-16, 1e-12), below(2.5e-3, 1e-12)
    ('< 1e-12', '2.5e-03')
    """
    return f"< {tol:.0e}" if x < tol else f"{x:.1e}"


def claim(figure: str, text: str, paper, reproduced, passed: bool) -> Claim:
    """Record a claim; values are shown as given (round them first).

    Under ``pyfric reproduce`` the claim is also appended to the file named
    by ``PYFRIC_CLAIMS_FILE`` (one per notebook), from which the table of
    ``reproduce/README.md`` is made.
    """
    c = Claim(str(figure), str(text), str(paper), str(reproduced), bool(passed))
    path = os.environ.get(_CLAIMS_FILE_ENV)
    if path:
        with open(path, "a") as fh:
            fh.write(json.dumps(asdict(c)) + "\n")
    return c


def _table(claims) -> str:
    rows = ["| figure | claim | paper | reproduced | pass |", "|---|---|---|---|---|"]
    for c in claims:
        rows.append(f"| {c.figure} | {c.claim} | {c.paper} | {c.reproduced} | "
                    f"{'yes' if c.passed else 'NO'} |")
    return "\n".join(rows)


def report(*claims: Claim) -> None:
    """Print the claims as a table, then assert that every one holds."""
    print(_table(claims))
    failed = [c.claim for c in claims if not c.passed]
    assert not failed, f"not reproduced: {failed}"


# --------------------------------------------------------------------------
# Schematics of the Kelvin element (Figs 1, 2)
# --------------------------------------------------------------------------

def draw_spring(ax, x, y0, y1, width, turns=5, **kw) -> None:
    """A zig-zag spring from (x, y0) to (x, y1); ``kw`` go to ``ax.plot``."""
    lead = 0.15 * (y1 - y0)
    ys = np.linspace(y0 + lead, y1 - lead, 2 * turns + 1)
    xs = x + width / 2 * np.array([0] + [(-1) ** k for k in range(2 * turns - 1)] + [0])
    ax.plot(np.r_[x, xs, x], np.r_[y0, ys, y1], **kw)


def draw_dashpot(ax, x, y0, y1, width, **kw) -> None:
    """A damper: a cylinder fixed at (x, y0), its piston rod ending at (x, y1)."""
    ym = y0 + 0.55 * (y1 - y0)
    yc = y0 + 0.25 * (y1 - y0)
    top = ym + 0.2 * (y1 - y0)
    ax.plot([x, x], [y0, yc], **kw)
    ax.plot([x - width / 2, x - width / 2, x + width / 2, x + width / 2],
            [top, yc, yc, top], **kw)
    ax.plot([x - 0.35 * width, x + 0.35 * width], [ym, ym], **kw)
    ax.plot([x, x], [ym, y1], **kw)


# --------------------------------------------------------------------------
# pyfric reproduce
# --------------------------------------------------------------------------

def _notebooks(directory: Path, figures) -> list[Path]:
    found = sorted(directory.glob("*.ipynb")) if directory.is_dir() else []
    if not found:
        raise FileNotFoundError(
            f"no notebooks in {directory}/: the notebooks are not installed with "
            "the package, they are in the reproduce/ folder of the pyfric repository. "
            "Run 'pyfric reproduce' from the root of a clone, or point at the "
            "folder with 'pyfric reproduce --notebooks DIR'")
    if figures:
        wanted = [f.lower() for f in figures]
        found = [p for p in found if any(p.stem.lower().startswith(w) for w in wanted)]
        if not found:
            raise ValueError(f"--figures {' '.join(figures)} matches no notebook in {directory}")
    return found


def _recorded_seconds(nb) -> float:
    """Wall time of the notebook's last recorded run (nbclient cell timings)."""
    from datetime import datetime

    total = 0.0
    for cell in nb.cells:
        timing = cell.get("metadata", {}).get("execution", {})
        try:
            t0 = datetime.fromisoformat(timing["iopub.execute_input"].replace("Z", "+00:00"))
            t1 = datetime.fromisoformat(timing["shell.execute_reply"].replace("Z", "+00:00"))
        except (KeyError, ValueError, AttributeError):
            continue
        total += max((t1 - t0).total_seconds(), 0.0)
    return total


def _write_table_into_readme(readme: Path, claims) -> None:
    text = readme.read_text() if readme.exists() else "# Reproduction\n"
    block = f"{_TABLE_BEGIN}\n{_table(claims)}\n{_TABLE_END}"
    if _TABLE_BEGIN in text and _TABLE_END in text:
        head, rest = text.split(_TABLE_BEGIN, 1)
        tail = rest.split(_TABLE_END, 1)[1]
        text = head + block + tail
    else:
        text = text.rstrip() + "\n\n" + block + "\n"
    with atomic_path(readme) as tmp:
        Path(tmp).write_text(text)


def _kernel_config(socket_prefix: Path):
    """nbclient configuration: a kernel on local IPC sockets.

    ipykernel warns about (and would need CurveZMQ keys for) its default
    TCP transport; a kernel started here is only ever reached from this
    machine, so Unix-domain sockets are the right transport.  Their files
    are ``socket_prefix-1`` ... (absolute: the kernel runs in the
    notebook's folder), one prefix per kernel so that kernels started at
    once never pick the same file.
    """
    import zmq
    from traitlets.config import Config

    config = Config()
    if zmq.has("ipc"):
        config.KernelManager.transport = "ipc"
        config.KernelManager.ip = str(socket_prefix)
    elif zmq.has("curve"):  # pragma: no cover - Windows: no IPC transport
        config.KernelManager.transport_encryption = "auto"
    return config


async def _execute_all(paths, *, jobs, timeout, env_for, done, sockets: Path):
    import asyncio

    import nbformat
    from nbclient import NotebookClient

    slots = asyncio.Semaphore(jobs)

    async def one(path, nb):
        async with slots:
            start = time.perf_counter()
            # shutdown_kernel="immediate": the notebook is done and its outputs are
            # in; a graceful shutdown of a kernel whose sweeps started a process
            # pool waits ~2.5 s for multiprocessing's resource tracker, which
            # ignores the kernel's SIGTERM to its children.
            client = NotebookClient(nb, timeout=timeout, kernel_name="python3",
                                    shutdown_kernel="immediate",
                                    config=_kernel_config(sockets / path.stem),
                                    resources={"metadata": {"path": str(path.parent)}})
            try:
                await client.async_execute(env=env_for(path))
                error = None
            except Exception as exc:  # a failed claim or an error in a cell
                error = exc
            done(path, nb, time.perf_counter() - start, error)

    books = [(path, nbformat.read(path, as_version=4)) for path in paths]
    # Longest first (by the last recorded run): the slowest notebook does
    # not start last and leave the other slots idle at the end.
    books.sort(key=lambda item: -_recorded_seconds(item[1]))
    await asyncio.gather(*(one(path, nb) for path, nb in books))


def run(notebooks_dir="reproduce", out="out/figures", figures=None, update=False,
        timeout=900, jobs=None) -> list[Claim]:
    """Execute the notebooks, save their figures into ``out``, return the claims.

    Parameters
    ----------
    notebooks_dir : path
        The folder of notebooks (the repository's ``reproduce/``).
    out : path
        Where the figures (PNG, PDF) and ``claims.jsonl`` go.
    figures : list of str, optional
        Only the notebooks whose names start with one of these; the table
        in ``notebooks_dir/README.md`` is rewritten only for a full run.
    update : bool
        Write each executed notebook back in place (how the committed
        outputs are refreshed).
    timeout : float
        Seconds allowed for one cell.
    jobs : int, optional
        Notebooks run at once (default: the number of cores).  Each
        notebook's sweeps get ``cores // jobs`` workers (at least 1)
        through ``PYFRIC_SWEEP_WORKERS``, unless that is already set.
    """
    import asyncio

    import nbformat

    from . import _validate as _v
    from .sweeps import WORKERS_ENV

    directory = Path(notebooks_dir)
    cores = os.cpu_count() or 1
    jobs = _v.integer("--jobs", cores if jobs is None else jobs, minimum=1)
    paths = _notebooks(directory, figures)
    jobs = min(jobs, len(paths))
    out = Path(out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    sweep_workers = os.environ.get(WORKERS_ENV) or str(max(1, cores // jobs))
    results = {}

    # claims (one file per notebook) and the kernels' sockets
    with tempfile.TemporaryDirectory(prefix="pyfric-reproduce-") as scratch:
        scratch = Path(scratch)

        def env_for(path):
            return {**os.environ, _FIGURE_DIR_ENV: str(out), WORKERS_ENV: sweep_workers,
                    _CLAIMS_FILE_ENV: str(scratch / f"{path.stem}.jsonl")}

        def done(path, nb, seconds, error):
            status = "ok" if error is None else "FAILED"
            print(f"{path.name:<40} {seconds:7.1f} s wall  {status}", flush=True)
            if update and error is None:
                with atomic_path(path) as tmp:
                    nbformat.write(nb, tmp)
            results[path] = error

        total = time.perf_counter()
        asyncio.run(_execute_all(paths, jobs=jobs, timeout=timeout, env_for=env_for,
                                 done=done, sockets=scratch))
        total = time.perf_counter() - total
        claims = []
        for path in paths:  # the table in the notebooks' order
            f = scratch / f"{path.stem}.jsonl"
            if f.exists():
                claims += [Claim(**json.loads(line)) for line in f.read_text().splitlines()]

    with atomic_path(out / _CLAIMS_FILE) as tmp:
        Path(tmp).write_text("".join(json.dumps(asdict(c)) + "\n" for c in claims))
    print()
    print(_table(claims))
    failures = [(path.name, exc) for path, exc in results.items() if exc is not None]
    if not figures and not failures:  # a partial table never replaces a full one
        _write_table_into_readme(directory / "README.md", claims)
    for name, exc in failures:
        text = re.sub(r"\x1b\[[0-9;]*m", "", str(exc))  # the traceback's colours
        print(f"\n{name} failed:\n{text[-2000:]}", file=sys.stderr)
    not_met = sum(not c.passed for c in claims)
    print(f"\nfigures (PNG, PDF) in {out}")
    print(f"{len(paths)} notebooks, {len(claims)} claims ({not_met} not reproduced) "
          f"in {total:.1f} s wall, {jobs} at a time")
    if failures or not_met:
        raise RuntimeError(f"{len(failures)} notebook(s) failed, "
                           f"{not_met} claim(s) not reproduced")
    return claims


def _run_cli(args) -> int:
    try:
        run(args.notebooks, args.out, args.figures, update=args.update, jobs=args.jobs)
    except RuntimeError as exc:
        print(f"pyfric reproduce: {exc}", file=sys.stderr)
        return 1
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "reproduce",
        help="regenerate the paper's figures from the notebooks in reproduce/",
        description=(
            "Execute the literate notebooks (one per figure of the paper; they are in "
            "the reproduce/ folder of the pyfric repository), several at once, save "
            "every figure as PNG and PDF, and print each claim of the paper beside "
            "its reproduced value."
        ),
    )
    p.add_argument("--figures", nargs="+", metavar="FIG",
                   help="only these notebooks, by name prefix (e.g. fig03 fig11)")
    p.add_argument("--out", default="out/figures", metavar="DIR",
                   help="directory for the PNG and PDF files (default: %(default)s)")
    p.add_argument("--notebooks", default="reproduce", metavar="DIR",
                   help="directory holding the notebooks (default: %(default)s)")
    p.add_argument("--jobs", type=int, metavar="N",
                   help="notebooks run at once (default: the number of cores); the "
                        "sweeps inside share the cores")
    p.add_argument("--update", action="store_true",
                   help="write the executed notebooks back in place (refresh committed outputs)")
    p.set_defaults(run=_run_cli)
