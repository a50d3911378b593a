"""Shared fixtures (the ROS ones live in rosutil.py)."""
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
os.environ.setdefault('MPLBACKEND', 'Agg')
from rosutil import ros  # noqa: E402,F401  (fixture)
