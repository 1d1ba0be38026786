"""Runs every figure of the paper, writes PNG/SVG, summary.json and report.html."""

from __future__ import annotations

import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

from varistiff.files.jsonio import dumps
from varistiff.paper import (
    arm,
    arm_sampling,
    collision,
    designs,
    experiments,
    explosive,
    fig10,
    fig15,
    scenarios,
    static,
)
from varistiff.paper.report import Claim, write_report
from varistiff.paper.scenarios import Outcome
from varistiff.results.plots import save
from varistiff.sim.sampled_loop import PoorlyDampedWarning
from varistiff.sim.testbed import TestBed

# (label, function returning one Outcome or a list of them), in the paper's order.
FIGURES: list[tuple[str, Callable[[], Any]]] = [
    ("Figs. 8, 9: VS-Joint diagrams", static.fig8_9),
    ("Fig. 10: controller structure", fig10.fig10),
    ("Fig. 11: QA-Joint diagram", static.fig11),
    ("Fig. 12: VS-Joint, 100 % and 10 % preset", lambda: scenarios.fig12_13("vs_joint", "fig12")),
    ("Fig. 13: QA-Joint, 100 % and 10 % preset", lambda: scenarios.fig12_13("qa_joint", "fig13")),
    ("Fig. 14: QA-Joint, motor PD only", scenarios.fig14),
    ("Fig. 15: compliance model against a bench measurement", fig15.fig15),
    ("Fig. 16: rectangular velocity profile, test bed and ideal", experiments.fig16),
    ("Fig. 17: hard impact, PD vs state feedback, test bed and ideal", experiments.fig17),
    ("Designs of (12): the paper's and the robust default", designs.compare),
    ("Arm: point-to-point moves of planar_2r and arm7", arm.point_to_point),
    ("Arm: impact on the arm7 elbow", arm.impact),
    ("Arm: outstretched against folded planar_2r", arm.coupling),
    ("Arm: arm7's light wrists at the 1 kHz control rate", arm_sampling.sampling),
    ("Explosive motions: the fastest throw, VSA against fixed preset and rigid", explosive.throw),
    ("Safety: a detected collision and the reactions side by side", collision.collision),
]


#: The experiments run on the test bed (Figs. 15-17): they take the bench's seed.
SEEDED = (fig15.fig15, experiments.fig16, experiments.fig17, collision.collision)


#: The last step after FIGURES (the steps are ``len(FIGURES) + 1``).
ANIMATION_STEP = "Arm: animation of planar_2r"


def reproduce(
    out_dir: str | Path,
    progress: Callable[[str], None] | None = None,
    testbed_seed: int = experiments.TESTBED_SEED,
) -> dict:
    """Runs every figure; returns {"summary": ..., "claims": [...], "files": [...],
    "report": path}. ``testbed_seed``: the seed of the test bed of Figs. 15-17 (an
    integer in [0, 2^32 - 1])."""
    TestBed(seed=testbed_seed)  # a bad seed fails before anything runs
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    outcomes: list[Outcome] = []
    files: dict[str, list[str]] = {}
    for label, fn in FIGURES:
        if progress:
            progress(label)
        # the figures run the paper's choices on purpose (PD in Fig. 14, the continuous
        # design on the arms): their sampled damping is in the metrics, not a warning
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", PoorlyDampedWarning)
            res = fn(seed=testbed_seed) if fn in SEEDED else fn()
        for o in res if isinstance(res, list) else [res]:
            outcomes.append(o)
            for stem, fig in o.figures.items():
                files[stem] = save(fig, str(out / stem))
    if progress:
        progress(ANIMATION_STEP)
    files["arm_planar_2r_animation"] = [arm.animation(out)]
    claims: list[Claim] = [c for o in outcomes for c in o.claims]
    summary = {o.name: o.metrics for o in outcomes}
    summary["claims"] = [
        {"figure": c.figure, "claim": c.text, "measured": c.measured, "reproduced": c.reproduced}
        for c in claims
    ]
    (out / "summary.json").write_text(dumps(summary) + "\n")
    report = write_report(out, files, claims, summary)
    return {"summary": summary, "claims": claims, "files": files, "report": report}
