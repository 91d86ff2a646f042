"""The study engine: what every study kind (a sweep, the league) shares.

A study is a TOML file that expands into numbered runs; the engine reads the file (:func:`read_toml`:
the syntax errors and the unknown tables and keys, each named), fingerprints it (:func:`fingerprint`:
the file's text, so a changed file is a different study), splits the runs into chunks, runs each chunk
as one Rust batch here or as one Dask task on a cluster, and streams the finished rows into
``DIR/results.partial.csv`` (so an interrupted study resumes where it stopped: ``DIR/<kind>.json``
holds the fingerprint it belongs to), then writes ``DIR/results.csv`` in run order
(:func:`run_study`). A kind is a :class:`Study`: its columns, its run count, how its runs chunk, and a
chunk runner that rebuilds everything from the file's text (so a Dask worker runs the same code as
this process).
"""
from __future__ import annotations

import hashlib
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable, List, Optional, Sequence, Tuple

from .._errors import InputError
from ..io.files import read_text, tomllib
from ..io.table import RowWriter, read_rows

__all__ = ["Study", "read_toml", "parse_toml", "check_keys", "fingerprint", "run_study", "plain_chunks"]


def fingerprint(text: str) -> str:
    """What identifies a study's runs: its file's content (16 hex digits of its SHA-256)."""
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def read_toml(path) -> Tuple[str, str, Path]:
    """A study file's text, its name for errors and its folder (relative paths inside it start there)."""
    path = Path(path)
    return read_text(path), str(path), path.resolve().parent


def parse_toml(text: str, where: str, tables: Sequence[str]) -> dict:
    """The TOML ``text``, whose top-level tables must be among ``tables``."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"invalid {where}: not valid TOML: {e}") from None
    unknown = sorted(set(data) - set(tables))
    if unknown:
        raise InputError(f"invalid {where}: unknown table {unknown[0]!r} (allowed: {', '.join(tables)})")
    return data


def check_keys(d: dict, allowed: Iterable[str], where: str, table: str = "", what: str = "") -> None:
    """Every key of ``d`` among ``allowed``, or an error naming the first stranger, where it is
    (``table``: ``[base]``, say; ``what``: ``for a drift scenario``) and what is allowed."""
    allowed = set(allowed)
    bad = sorted(set(d) - allowed)
    if bad:
        at = f"{table} has an unknown key" if table else "unknown key"
        raise InputError(f"invalid {where}: {at} {bad[0]!r}{' ' + what if what else ''} "
                         f"(allowed: {', '.join(sorted(allowed))})")


def plain_chunks(todo: Sequence[int], chunk: int) -> List[List[int]]:
    """``todo`` cut into consecutive chunks of at most ``chunk`` runs."""
    return [list(todo[k:k + chunk]) for k in range(0, len(todo), chunk)]


@dataclass(frozen=True)
class Study:
    """A study kind's part: ``kind`` (the stamp's name), ``text`` (the file's, fingerprinted),
    ``config`` (its path), ``columns`` of its rows, ``total`` runs, ``chunks(todo, chunk)``,
    ``run(rows, threads)`` (here) and ``task`` (a module-level function and its leading arguments, so
    that ``task[0](*task[1], rows, 1)`` runs a chunk on a Dask worker)."""

    kind: str
    text: str
    config: Path
    columns: Tuple[str, ...]
    total: int
    chunks: Callable[[Sequence[int], int], List[List[int]]]
    run: Callable[[Sequence[int], int], List[dict]]
    task: Tuple[Callable, tuple]

    @property
    def fingerprint(self) -> str:
        return fingerprint(self.text)


def run_study(study: Study, out_dir, *, workers: int = 0, chunk: int = 16, client=None,
              progress: Optional[Callable[[int, int], None]] = None) -> Tuple[Path, List[dict], float, int]:
    """Run (or resume) ``study`` into ``out_dir``: returns ``(results.csv, its rows as text cells in run
    order, the seconds the runs took, how many ran now)``.

    ``workers``: threads of each local batch (0: one per core). ``client``: a ``dask.distributed``
    client; each chunk is then one task. ``progress(done, total)`` is called as chunks finish.
    """
    if not (isinstance(chunk, int) and chunk >= 1):
        raise InputError(f"invalid --chunk = {chunk!r}: a whole number >= 1")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    stamp = out / f"{study.kind}.json"
    if stamp.exists():
        held = json.loads(stamp.read_text()).get("fingerprint")
        if held != study.fingerprint:
            raise InputError(f"invalid --out {out}: it holds the results of another {study.kind} (fingerprint {held}, "
                             f"this one {study.fingerprint}); choose another folder")
    stamp.write_text(json.dumps({"fingerprint": study.fingerprint, "config": str(Path(study.config).resolve())}))
    partial = out / "results.partial.csv"
    done = {int(r["run"]) for r in read_rows(partial)}
    todo = [i for i in range(study.total) if i not in done]
    count = study.total - len(todo)
    t0 = time.perf_counter()
    with RowWriter(partial, study.columns) as w:
        def write(rows):
            nonlocal count
            w.write(rows)
            count += len(rows)
            if progress is not None:
                progress(count, study.total)

        chunks = study.chunks(todo, chunk)
        if client is None:
            for ch in chunks:
                write(study.run(ch, workers))
        else:
            from distributed import as_completed

            fn, args = study.task
            futures = [client.submit(fn, *args, ch, 1, pure=False) for ch in chunks]
            for fut in as_completed(futures):
                write(fut.result())
    seconds = time.perf_counter() - t0
    rows = sorted(read_rows(partial), key=lambda r: int(r["run"]))
    results = out / "results.csv"
    if results.exists():
        results.unlink()
    with RowWriter(results, study.columns) as w:
        w.write(rows)
    return results, rows, seconds, len(todo)
