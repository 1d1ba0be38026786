"""Prints the requirements of pyproject.toml's [project] dependencies and the named extras,
one per line, for `pip install -r`: scripts/test.sh installs them while cargo compiles,
and installs the package itself afterwards with --no-deps.

Usage: python scripts/requirements.py [EXTRA ...]
"""

import pathlib
import sys

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10: scripts/test.sh falls back to one pip install
    sys.exit(3)

project = tomllib.loads(
    (pathlib.Path(__file__).resolve().parents[1] / "pyproject.toml").read_text()
)
lines = list(project["project"]["dependencies"])
lines += list(project["build-system"]["requires"])  # the editable build runs without isolation
for extra in sys.argv[1:]:
    lines += project["project"]["optional-dependencies"][extra]
print("\n".join(dict.fromkeys(lines)))
