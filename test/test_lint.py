"""The tree is clean under ruff with the repository's configuration (ruff.toml: pycodestyle,
pyflakes, bugbear, pyupgrade; 99 columns). What `make lint` runs."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_ruff_finds_nothing():
    r = subprocess.run([sys.executable, '-m', 'ruff', 'check', '--no-cache', '--output-format',
                        'concise', str(ROOT)], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_ruff_sees_a_defect(tmp_path):
    """The check can fail: an unused import and a long line in a file under the same config."""
    bad = tmp_path / 'bad.py'
    bad.write_text('import os\n' + 'x = 1  # ' + 'y' * 100 + '\n')
    r = subprocess.run([sys.executable, '-m', 'ruff', 'check', '--no-cache', '--config',
                        str(ROOT / 'ruff.toml'), '--output-format', 'concise', str(bad)],
                       capture_output=True, text=True)
    assert r.returncode == 1 and 'F401' in r.stdout and 'E501' in r.stdout, r.stdout
