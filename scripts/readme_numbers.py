"""Write README's generated blocks (the demo's conclusions and state counts, the default models' orders,
the analog table, the tunable FMU's run, examples/tunable_temperature.py, the update on the bundled survey,
examples/atlas_fire_survey.py) and its demo figures (the sweep,
the torque diagram) from a fresh run of the demo's comparison.

.venv/bin/python scripts/readme_numbers.py
"""

from __future__ import annotations

import runpy
import shutil
import tempfile
from pathlib import Path

from modal_model import load_case
from response.compare import Settings, run_comparison
from response.report.comparison import summary, write_comparison
from response.report.demo_numbers import analog_block, demo_block, orders_block, replace_block
from response.signals import Chug
from response.threads import limit_native_threads

if __name__ == "__main__":
    limit_native_threads()  # the command line's policy: the reduced orders follow the round-off
    readme = Path(__file__).parents[1] / "README.md"
    case = load_case("atlas-fire")
    comparison = run_comparison(case, Chug(), Settings())  # `make demo`'s numbers (--verify adds checks only)
    text = replace_block(
        readme.read_text(encoding="utf-8"), "demo-numbers", demo_block(comparison, summary(comparison))
    )
    text = replace_block(text, "model-orders", orders_block(case))
    text = replace_block(text, "analog-table", analog_block(case))
    tunable = runpy.run_path(str(readme.parent / "examples" / "tunable_temperature.py"))
    text = replace_block(text, "tunable-run", tunable["table"]())
    survey = runpy.run_path(str(readme.parent / "examples" / "atlas_fire_survey.py"))
    readme.write_text(replace_block(text, "update-run", survey["table"]()), encoding="utf-8")
    figures = readme.parent / "docs" / "figures"
    with tempfile.TemporaryDirectory() as folder:
        out = write_comparison(comparison, Path(folder) / "demo")
        for name in ("sweep", "torque_diagram"):
            shutil.copyfile(out / f"{name}.png", figures / f"{name}_atlas_fire.png")
    print(f"wrote {readme} and {figures}/sweep_atlas_fire.png, torque_diagram_atlas_fire.png")
