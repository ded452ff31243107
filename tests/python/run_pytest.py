#!/usr/bin/env python3
"""Runs the Python module's tests (ctest Python.Module) with the interpreter
the module was built for; exit 77 (skipped) when it lacks numpy or pytest,
or when the module was not built (no pybind11-dev)."""
import os
import sys

for name in ('numpy', 'pytest'):
    try:
        __import__(name)
    except ImportError:
        print(f'SKIP: {sys.executable} has no {name} (Debian: python3-{name})')
        sys.exit(77)
try:
    import volumeflies  # noqa: F401
except ImportError as e:
    print(f'SKIP: the volumeflies module is not importable from PYTHONPATH={os.environ.get("PYTHONPATH", "")}: {e}')
    sys.exit(77)
import pytest

here = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
sys.exit(pytest.main(['-q', '-p', 'no:cacheprovider', here] + sys.argv[2:]))
