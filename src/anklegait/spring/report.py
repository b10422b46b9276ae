"""Files of a finished study: ``study.json`` and (optionally) its pictures.

The tables (``tables.md``, the CLI's and the demo's) are presentation and live in
:mod:`anklegait.report.sections.spring`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from anklegait._json import write_json

if TYPE_CHECKING:
    from anklegait.spring.study import StudyResult


def clean_json(o: Any) -> Any:
    """NaN -> None recursively so the JSON is standard."""
    if isinstance(o, float) and math.isnan(o):
        return None
    if isinstance(o, dict):
        return {k: clean_json(v) for k, v in o.items()}
    if isinstance(o, list | tuple):
        return [clean_json(v) for v in o]
    return o


def write_study_json(res: StudyResult, out: Path) -> Path:
    """``out/study.json`` (:meth:`StudyResult.to_json`; standard JSON: NaN written as null)."""
    return write_json(out / "study.json", clean_json(res.to_json()))


def write_study_outputs(res: StudyResult, out: Path, pictures: bool = True) -> list[Path]:
    """study.json and (optionally) the single-factor plot, the L16 choice's drawing and the
    chosen design's stress map."""
    files = [write_study_json(res, out)]
    if pictures:
        from anklegait.spring.draw import draw_spring
        from anklegait.spring.figures import single_factor_plot, stress_map
        from anklegait.spring.params import SpringParams
        from anklegait.spring.solve import design_from_dict, evaluate
        from anklegait.spring.study import FACTOR_LABELS

        labelled = [{**r, "factor": FACTOR_LABELS[r["factor"]]} for r in res.single_factor]
        files.append(single_factor_plot(labelled, out / "single_factor.png"))
        l16 = SpringParams(**res.l16_choice["params"])
        files.append(draw_spring(l16, out / "l16_drawing.png", "seed's L16 choice"))
        ch = res.chosen
        if ch:
            p = design_from_dict(ch["params"], ch["family"])
            sol = evaluate(p, ch["mesh_mm"], res.settings.spring_torque_nm)
            files.append(stress_map(sol, out / "chosen_stress.png"))
    return files
