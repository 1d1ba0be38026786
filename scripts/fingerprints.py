"""Fingerprints of the single joint's results: a SHA-256 of every logged signal's bytes
per run, for the built-in joints at the 100 % and 10 % presets under both designs of the
state feedback, the fixed-gain and PD baselines (a step move, gravity, the full model).

    python scripts/fingerprints.py write FILE     # before a change
    python scripts/fingerprints.py check FILE     # after it: exit 1 on any difference

The results stay what they were to the bit (DEVELOPERS.md); the hashes hold on one machine
kind (libm), so compare two builds on the same machine, never across machines.
"""

from __future__ import annotations

import hashlib
import json
import sys
import warnings

import numpy as np
import varistiff as vs
from varistiff.sim.joint import ControllerSpec


def runs():
    step = vs.Step(q0=0.0, q1=0.5, t0=0.5, duration=0.5)
    for name in vs.builtin_joints():
        for preset in (1.0, 0.1):
            for kind, design in (("state-feedback", "robust"), ("state-feedback", "paper"),
                                 ("fixed-gain", "paper"), ("pd", "paper")):
                spec = ControllerSpec(kind=kind, design=design)
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    r = vs.simulate(name, spec, preset=preset, reference=step, duration=2.0,
                                    gravity=vs.Gravity(1.0, 0.2), raise_on_error=False)
                yield f"{name} {preset} {kind} {design}", r


def fingerprints() -> dict[str, str]:
    out = {}
    for key, r in runs():
        h = hashlib.sha256()
        for col in vs.results.joint.COLUMNS:
            h.update(np.ascontiguousarray(r[col], dtype=np.float64).tobytes())
        out[key] = h.hexdigest()
    return out


def main(argv: list[str]) -> int:
    if len(argv) != 3 or argv[1] not in ("write", "check"):
        print("usage: python scripts/fingerprints.py write|check FILE", file=sys.stderr)
        return 2
    mode, path = argv[1], argv[2]
    got = fingerprints()
    if mode == "write":
        with open(path, "w") as f:
            json.dump(got, f, indent=1)
        print(f"{len(got)} fingerprints written to {path}")
        return 0
    with open(path) as f:
        want = json.load(f)
    diff = [k for k in want if got.get(k) != want[k]]
    print(f"{len(want) - len(diff)}/{len(want)} runs bit-identical")
    for k in diff:
        print("  differs:", k)
    return 1 if diff or set(got) != set(want) else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
