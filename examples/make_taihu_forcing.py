"""Write the gridded forcing of taihu_gridded.toml: a growth raster and a current field.

    python examples/make_taihu_forcing.py [FOLDER]

- ``taihu_growth.asc``: ESRI ASCII grid on lon/lat, the normal speed of the patch edge in
  m/h, fastest near the nutrient-rich inflows of the north-west shore.
- ``taihu_currents.npz``: an anticlockwise wind-driven gyre (m/s) that strengthens over two
  days: arrays ``lon`` (nx), ``lat`` (ny), ``time_s`` (nt), ``u`` and ``v`` (nt, ny, nx).

Both are synthetic and deterministic (no randomness), for the example only.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

LON = np.round(np.arange(119.85, 120.651, 0.05), 4)
LAT = np.round(np.arange(30.90, 31.601, 0.05), 4)
CENTRE = (120.20, 31.20)


def growth_m_per_h(lon: np.ndarray, lat: np.ndarray) -> np.ndarray:
    """The growth speed field (m/h): 10 everywhere, up to 60 near 119.95E 31.40N."""
    return 10.0 + 50.0 * np.exp(-((lon - 119.95) ** 2 + (lat - 31.40) ** 2) / 0.15**2)


def gyre(lon: np.ndarray, lat: np.ndarray, strength: float) -> tuple[np.ndarray, np.ndarray]:
    """An anticlockwise solid-body gyre about CENTRE, ``strength`` m/s at 0.2 degrees."""
    dx = (lon - CENTRE[0]) * np.cos(np.radians(CENTRE[1]))
    dy = lat - CENTRE[1]
    taper = np.exp(-(dx**2 + dy**2) / 0.3**2)
    return -strength * dy / 0.2 * taper, strength * dx / 0.2 * taper


def write(folder: Path) -> None:
    """Write both files into ``folder``."""
    lon, lat = np.meshgrid(LON, LAT)
    g = growth_m_per_h(lon, lat)
    header = (
        f"ncols {LON.size}\nnrows {LAT.size}\nxllcenter {LON[0]}\nyllcenter {LAT[0]}\n"
        "cellsize 0.05\nNODATA_value -9999\n"
    )
    rows = "\n".join(" ".join(f"{v:.2f}" for v in row) for row in g[::-1])  # north first
    (folder / "taihu_growth.asc").write_text(header + rows + "\n")
    layers = [gyre(lon, lat, s) for s in (0.01, 0.05)]
    np.savez(
        folder / "taihu_currents.npz",
        lon=LON,
        lat=LAT,
        time_s=np.array([0.0, 172800.0]),
        u=np.stack([u for u, _ in layers]),
        v=np.stack([v for _, v in layers]),
    )


if __name__ == "__main__":
    write(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent)
