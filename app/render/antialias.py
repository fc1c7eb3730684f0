"""Anti-aliasing of a rendered frame on the CPU: FXAA's edge blend, on its edge pixels only.

OSMesa renders no MSAA, VTK's FXAA pass leaves the 2D furniture (north arrow, scale bar,
legend) jagged and costs 60-90 ms a 1280x960 frame in the software renderer, and SSAA
renders five times the pixels (about 0.18 s). :func:`smooth_edges` does what FXAA 3.11
(T. Lottes, NVIDIA 2011) does, on the read-back picture: it finds the pixels at a
contrasted edge, follows each edge both ways to the ends of its stair step, and blends the
pixel with its neighbour across the edge by the share of it that the sloped edge through
the step's ends covers. Only edge pixels are visited (a few percent of a frame), so it costs
a few milliseconds a 1280x960 frame, and a line is never moved or widened by more than a
pixel: a pixel only takes some of its neighbour's colour.
"""

from __future__ import annotations

import cv2
import numpy as np
from numba import njit

__all__ = ["smooth_edges"]

#: Smallest luma range (0-1) around a pixel that counts as an edge, and the range relative to
#: the brightest neighbour that does: FXAA's "quality" thresholds.
EDGE_MIN, EDGE_RELATIVE = 0.0312, 0.125
#: How many pixels along an edge are searched for the end of its stair step, each way.
SEARCH = 8
#: FXAA's blend of single-pixel detail, below its default 0.75: the text is already
#: anti-aliased by FreeType, and a thin front line should stay a line.
SUBPIXEL = 0.5

_CROSS = cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3))


def smooth_edges(
    image: np.ndarray, *, search: int = SEARCH, subpixel: float = SUBPIXEL
) -> np.ndarray:
    """Return ``image`` with its aliased edges blended as FXAA blends them.

    Parameters
    ----------
    image : numpy.ndarray
        uint8 RGB (height, width, 3), a rendered frame.
    search : int, optional
        Pixels searched along an edge, each way, for the end of a stair step; a longer
        step is blended as if it ended there.
    subpixel : float, optional
        Blend (0 to 1) of single-pixel detail with its surroundings.

    Returns
    -------
    numpy.ndarray
        A new uint8 array of the same shape; pixels away from an edge are unchanged.

    Raises
    ------
    ValueError
        When ``image`` is not uint8 RGB, or ``search`` or ``subpixel`` is out of range.
    """
    image = np.asarray(image)
    if image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] != 3:
        raise ValueError(
            f"image must be uint8 (height, width, 3), not {image.dtype} {image.shape}"
        )
    if search < 1:
        raise ValueError(f"search must be >= 1 pixel, not {search!r}")
    if not 0.0 <= subpixel <= 1.0:
        raise ValueError(f"subpixel must be within 0 to 1, not {subpixel!r}")
    image = np.ascontiguousarray(image)
    out = image.copy()
    grey = cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
    brightest = cv2.dilate(grey, _CROSS, borderType=cv2.BORDER_REPLICATE)
    spread = cv2.subtract(brightest, cv2.erode(grey, _CROSS, borderType=cv2.BORDER_REPLICATE))
    # an edge: a luma spread over EDGE_MIN and over EDGE_RELATIVE (1/8) of the brightest
    floor = cv2.max(np.right_shift(brightest, 3), round(255 * EDGE_MIN) + 1)
    points = cv2.findNonZero(cv2.compare(spread, floor, cv2.CMP_GE))
    if points is not None:
        points = points.reshape(-1, 2)
        _blend(image, grey, points, int(search), float(subpixel), out)
    return out


@njit(cache=True)
def _luma(grey: np.ndarray, y: int, x: int) -> float:
    """Return the luma (0-255) at (y, x), clamped to the picture as a texture is."""
    height, width = grey.shape
    return float(grey[min(max(y, 0), height - 1), min(max(x, 0), width - 1)])


@njit(cache=True)
def _blend(image, grey, points, search, subpixel, out):  # noqa: C901 - FXAA's one pass
    """Blend each edge pixel ``points[k] = (x, y)`` of ``image`` into ``out`` (FXAA 3.11)."""
    height, width = grey.shape
    dist = np.empty(2)  # each side: pixels to the end of the stair step (reused: no heap)
    end = np.empty(2)  # and the edge's luma there, less the middle
    for k in range(points.shape[0]):
        x, y = points[k, 0], points[k, 1]
        m = _luma(grey, y, x)
        n, s = _luma(grey, y - 1, x), _luma(grey, y + 1, x)
        w, e = _luma(grey, y, x - 1), _luma(grey, y, x + 1)
        nw, ne = _luma(grey, y - 1, x - 1), _luma(grey, y - 1, x + 1)
        sw, se = _luma(grey, y + 1, x - 1), _luma(grey, y + 1, x + 1)
        spread = max(m, n, s, w, e) - min(m, n, s, w, e)
        if spread <= 0.0:
            continue
        # a horizontal edge (luma changes up-down) is blended up or down, followed along x
        across_rows = 2 * abs(n + s - 2 * m) + abs(nw + sw - 2 * w) + abs(ne + se - 2 * e)
        across_cols = 2 * abs(w + e - 2 * m) + abs(nw + ne - 2 * n) + abs(sw + se - 2 * s)
        horizontal = across_rows >= across_cols
        before, after = (n, s) if horizontal else (w, e)
        grad_before, grad_after = abs(before - m), abs(after - m)
        sign = -1 if grad_before >= grad_after else 1
        other = before if sign < 0 else after
        dy, dx = (sign, 0) if horizontal else (0, sign)
        ty, tx = (0, 1) if horizontal else (1, 0)
        mid = 0.5 * (m + other)
        gradient = 0.25 * max(grad_before, grad_after)

        # follow the edge both ways, half way across it, until its luma leaves the middle
        for side in range(2):
            direction = -1 if side == 0 else 1
            dist[side] = search
            for step in range(1, search + 1):
                yy, xx = y + direction * step * ty, x + direction * step * tx
                end[side] = 0.5 * (_luma(grey, yy, xx) + _luma(grey, yy + dy, xx + dx)) - mid
                if abs(end[side]) >= gradient:
                    dist[side] = step
                    break
        nearer = 0 if dist[0] < dist[1] else 1
        offset = 0.0
        # the step is blended on the side of it where the edge's luma crosses the middle,
        # when the edge goes on there one pixel further from the neighbour (a stair step,
        # not the corner of a rectangle, whose sides are not blended)
        if (end[nearer] < 0.0) != (m - mid < 0.0):
            direction = -1 if nearer == 0 else 1
            far = _luma(
                grey,
                y + direction * int(dist[nearer]) * ty - dy,
                x + direction * int(dist[nearer]) * tx - dx,
            )
            if abs(far - m) <= abs(far - other):
                offset = 0.5 - dist[nearer] / (dist[0] + dist[1])
        local = (2 * (n + s + w + e) + (nw + ne + sw + se)) / 12.0
        sub = min(abs(local - m) / spread, 1.0)
        sub = ((-2.0 * sub + 3.0) * sub * sub) ** 2 * subpixel
        offset = max(offset, sub)
        if offset <= 0.0:
            continue
        oy, ox = min(max(y + dy, 0), height - 1), min(max(x + dx, 0), width - 1)
        for c in range(3):
            value = (1.0 - offset) * image[y, x, c] + offset * image[oy, ox, c]
            out[y, x, c] = np.uint8(value + 0.5)
