"""The README's library example runs and prints what it says."""

from __future__ import annotations

import math
import re

from conftest import ROOT


def test_readme_library_example_gives_the_analytic_area(capsys):
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) == 1
    exec(compile(blocks[0], "README.md", "exec"), {})  # noqa: S102 - our own README
    area_km2 = float(capsys.readouterr().out.split()[0])
    # a disc growing at 1 km/day for two days from 1.5 km: radius 3.5 km
    assert math.isclose(area_km2, math.pi * 3.5**2, rel_tol=0.01)
