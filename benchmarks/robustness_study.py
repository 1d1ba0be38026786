"""The full robustness study of issue 14 and its table in docs/robustness.md.

Both joints, presets 0.1, 0.5 and 1.0, the step and the impact scenario, all error sources
on, the default scheduled state feedback (robust design), the paper's design, the
fixed-gain baseline and motor PD; checks the issue's targets and writes the table between
the markers of docs/robustness.md and every number to a JSON file:

    python benchmarks/robustness_study.py [--cases 200] [--seed 0] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

BEGIN, END = "<!-- study:begin -->", "<!-- study:end -->"
JOINTS = ("vs_joint", "qa_joint")
PRESETS = (0.1, 0.5, 1.0)
SCENARIOS = ("step", "impact")
CONTROLLERS = {
    "state-feedback": "state-feedback",
    "paper": {"kind": "state-feedback", "design": "paper"},
    "fixed-gain": "fixed-gain",
    "pd": "pd",
}
KEYS = (
    "stable_fraction",
    "settled_fraction",
    "settling_time_median",
    "residual_rms_median",
    "energy_decay_median",
    "faster_than_pd_fraction",
)


def run(n_cases: int, seed: int) -> dict:
    """{joint: {scenario: {preset: {controller: metrics}}}}."""
    from varistiff.studies.robustness import study

    out: dict = {}
    for joint in JOINTS:
        for scen in SCENARIOS:
            for p in PRESETS:
                r = study(
                    joint, n_cases, seed, preset=p, scenario=scen, controllers=CONTROLLERS,
                    progress=False,
                )  # fmt: skip
                out.setdefault(joint, {}).setdefault(scen, {})[str(p)] = {
                    k: {m: v[m] for m in KEYS if m in v} for k, v in r["controllers"].items()
                }
    return out


def targets(res: dict) -> list[tuple[str, bool]]:
    """Issue 14's targets, each as (text, met)."""
    checks = []
    for joint, by_scen in res.items():
        for scen, by_p in by_scen.items():
            for p, c in by_p.items():
                sf, fixed = c["state-feedback"], c["fixed-gain"]
                where = f"{joint} {scen} {p}"
                checks.append((f"{where}: stable 100 %", sf["stable_fraction"] == 1.0))
                checks.append((f"{where}: settles >= 99 %", sf["settled_fraction"] >= 0.99))
                if scen == "step":
                    lim = 0.5 if p == "0.1" else 1.0
                    checks.append(
                        (
                            f"{where}: residual <= {lim} x fixed",
                            sf["residual_rms_median"] <= lim * fixed["residual_rms_median"],
                        )
                    )
                    checks.append(
                        (
                            f"{where}: settling <= 1.2 x fixed",
                            sf["settling_time_median"] <= 1.2 * fixed["settling_time_median"],
                        )
                    )
                else:
                    checks.append(
                        (
                            f"{where}: energy decay 2x faster than PD in >= 95 %",
                            sf["faster_than_pd_fraction"] >= 0.95,
                        )
                    )
    return checks


def _f(v: float, fmt: str) -> str:
    return "-" if v != v else format(v, fmt)


def table(res: dict, n_cases: int, seed: int) -> str:
    lines = [
        f"{n_cases} cases per setting, seed {seed}, all error sources on.",
        "",
        "| joint | scenario | preset | controller | stable | settled | settling median (s) "
        "| residual RMS median (rad) | energy decay median (s) | 2x faster than PD |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for joint, by_scen in res.items():
        for scen, by_p in by_scen.items():
            for p, c in by_p.items():
                for k, v in c.items():
                    f = v.get("faster_than_pd_fraction")
                    lines.append(
                        f"| {joint} | {scen} | {p} | {k} | {v['stable_fraction']:.0%} "
                        f"| {v['settled_fraction']:.0%} | {_f(v['settling_time_median'], '.3g')} "
                        f"| {_f(v['residual_rms_median'], '.2e')} "
                        f"| {_f(v.get('energy_decay_median', float('nan')), '.3g')} "
                        f"| {'-' if f is None else format(f, '.0%')} |"
                    )
    checks = targets(res)
    missed = [t for t, ok in checks if not ok]
    lines += ["", f"Targets met: {len(checks) - len(missed)} of {len(checks)}."]
    lines += [f"- missed: {t}" for t in missed]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cases", type=int, default=200)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", type=Path, default=None)
    p.add_argument("--doc", type=Path, default=Path(__file__).parent.parent / "docs/robustness.md")
    a = p.parse_args(argv)
    res = run(a.cases, a.seed)
    if a.json is not None:
        a.json.write_text(json.dumps(res, indent=1) + "\n")
    src = a.doc.read_text()
    i, j = src.index(BEGIN) + len(BEGIN), src.index(END)
    a.doc.write_text(src[:i] + "\n" + table(res, a.cases, a.seed) + src[j:])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
