"""Files the package generates from its own sources (urdf/, layouts/): write them, or check
that the shipped ones are current."""
from __future__ import annotations

import sys
from pathlib import Path


def write_files(files: dict[str, str], out: Path) -> int:
    """Write ``files`` ({name: text}) into ``out``; 0."""
    out.mkdir(exist_ok=True)
    for name, text in files.items():
        (out / name).write_text(text)
        print(f'wrote {out / name}')
    return 0


def check_files(files: dict[str, str], out: Path, command: str) -> int:
    """1 (each stale file named, with the ``command`` that rewrites it) unless every file of
    ``files`` in ``out`` has exactly its text; else 0."""
    stale = [n for n, text in files.items()
             if not (out / n).exists() or (out / n).read_text() != text]
    for n in stale:
        print(f'{out / n}: stale (run `{command}`)', file=sys.stderr)
    return 1 if stale else 0
