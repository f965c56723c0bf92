"""Reproducing the paper's figures: ``pyfric reproduce`` and notebook helpers.

Each notebook in ``reproduce/`` regenerates one figure.  Inside a notebook:

* :func:`save_figure` writes the figure as PNG and PDF into the directory
  named by the environment variable ``PYFRIC_FIGURE_DIR`` (set by
  ``pyfric reproduce``; unset under ``pytest --nbval``, so tests write
  nothing);
* :func:`claim` states one of the paper's claims with the paper's value and
  the reproduced one, and :func:`report` prints them as a table and asserts
  every one, so a notebook that stops reproducing the paper fails.

``pyfric reproduce`` executes the notebooks with nbclient, collects every
claim and prints (and writes into ``reproduce/README.md``) the table
figure / claim / paper / reproduced / pass.
"""

from __future__ import annotations

import json
import os
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

from ._files import atomic_path

__all__ = ["Claim", "claim", "report", "save_figure", "run"]

_FIGURE_DIR_ENV = "PYFRIC_FIGURE_DIR"
_CLAIMS_FILE = "claims.jsonl"
_TABLE_BEGIN = "<!-- reproduction table: written by `pyfric reproduce` -->"
_TABLE_END = "<!-- end of reproduction table -->"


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


def claim(figure: str, text: str, paper, reproduced, passed: bool) -> Claim:
    """Record a claim; values are shown as given (round them first)."""
    c = Claim(str(figure), str(text), str(paper), str(reproduced), bool(passed))
    d = _figure_dir()
    if d is not None:
        d.mkdir(parents=True, exist_ok=True)
        with open(d / _CLAIMS_FILE, "a") as fh:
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
# pyfric reproduce
# --------------------------------------------------------------------------

def _notebooks(directory: Path, figures) -> list[Path]:
    found = sorted(directory.glob("*.ipynb"))
    if not found:
        raise FileNotFoundError(f"no notebooks in {directory}")
    if figures:
        wanted = [f.lower() for f in figures]
        found = [p for p in found if any(p.stem.lower().startswith(w) for w in wanted)]
        if not found:
            raise ValueError(f"--figures {' '.join(figures)} matches no notebook in {directory}")
    return found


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


def run(notebooks_dir="reproduce", out="out/figures", figures=None, update=False,
        timeout=900) -> list[Claim]:
    """Execute the notebooks, save their figures into ``out``, return the claims.

    ``update=True`` writes each executed notebook back in place (how the
    committed outputs are refreshed).
    """
    import nbformat
    from nbclient import NotebookClient

    directory = Path(notebooks_dir)
    out = Path(out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    claims_file = out / _CLAIMS_FILE
    if claims_file.exists():
        claims_file.unlink()
    env_before = os.environ.get(_FIGURE_DIR_ENV)
    os.environ[_FIGURE_DIR_ENV] = str(out)
    total = time.perf_counter()
    failures = []
    try:
        for path in _notebooks(directory, figures):
            nb = nbformat.read(path, as_version=4)
            start = time.perf_counter()
            client = NotebookClient(nb, timeout=timeout, kernel_name="python3",
                                    resources={"metadata": {"path": str(path.parent)}})
            try:
                client.execute()
                status = "ok"
            except Exception as exc:  # a failed claim or an error in a cell
                status = "FAILED"
                failures.append((path.name, exc))
            print(f"{path.name:<40} {time.perf_counter() - start:7.1f} s wall  {status}",
                  flush=True)
            if update and status == "ok":
                with atomic_path(path) as tmp:
                    nbformat.write(nb, tmp)
    finally:
        if env_before is None:
            os.environ.pop(_FIGURE_DIR_ENV, None)
        else:
            os.environ[_FIGURE_DIR_ENV] = env_before
    print(f"{'all notebooks':<40} {time.perf_counter() - total:7.1f} s wall")
    claims = []
    if claims_file.exists():
        claims = [Claim(**json.loads(line)) for line in claims_file.read_text().splitlines()]
    print()
    print(_table(claims))
    if not figures:
        _write_table_into_readme(directory / "README.md", claims)
    print(f"\nfigures (PNG, PDF) in {out}")
    for name, exc in failures:
        print(f"\n{name} failed:\n{str(exc)[-2000:]}", file=sys.stderr)
    if failures or not all(c.passed for c in claims):
        raise RuntimeError(f"{len(failures)} notebook(s) failed, "
                           f"{sum(not c.passed for c in claims)} claim(s) not reproduced")
    return claims


def _run_cli(args) -> int:
    try:
        run(args.notebooks, args.out, args.figures, update=args.update)
    except RuntimeError as exc:
        print(f"pyfric reproduce: {exc}", file=sys.stderr)
        return 1
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "reproduce",
        help="regenerate the paper's figures from the notebooks in reproduce/",
        description=(
            "Execute the literate notebooks (one per figure of the paper), save every "
            "figure as PNG and PDF, and print each claim of the paper beside its "
            "reproduced value."
        ),
    )
    p.add_argument("--figures", nargs="+", metavar="FIG",
                   help="only these notebooks, by name prefix (e.g. fig03 fig11)")
    p.add_argument("--out", default="out/figures", metavar="DIR",
                   help="directory for the PNG and PDF files (default: %(default)s)")
    p.add_argument("--notebooks", default="reproduce", metavar="DIR",
                   help="directory holding the notebooks (default: %(default)s)")
    p.add_argument("--update", action="store_true",
                   help="write the executed notebooks back in place (refresh committed outputs)")
    p.set_defaults(run=_run_cli)
