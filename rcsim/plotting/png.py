"""A PNG writer for rcsim's figures (the reproduction's and the campaign's): the rendered RGBA
buffer, rows unfiltered, zlib level 1.

Pillow (matplotlib's PNG path) picks a filter per row by trying all five, which is most of
its encoding time: for a 1400 x 1020 figure it took 70 ms at compression level 1, this takes
23 ms for a file of the same size (about 200 KB; measured on this machine). Flat plot
backgrounds compress as well unfiltered. The pixels are exactly the figure's (tests decode
the file and compare).
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

from ..io.store import write_bytes

_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_INCH_PER_M = 39.37007874015748


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def png_bytes(rgba: np.ndarray, dpi: float | None = None, text: dict[str, str] | None = None,
              level: int = 1) -> bytes:
    """A PNG (8-bit RGBA, filter type 0 on every row) of ``rgba`` (height, width, 4) uint8, with
    the resolution ``dpi`` (pHYs) and ``text`` (tEXt, Latin-1) if given."""
    rgba = np.ascontiguousarray(rgba, dtype=np.uint8)
    if rgba.ndim != 3 or rgba.shape[2] != 4:
        raise ValueError(f"need an (height, width, 4) RGBA array, got shape {rgba.shape}")
    h, w, _ = rgba.shape
    raw = np.empty((h, 1 + 4 * w), dtype=np.uint8)
    raw[:, 0] = 0  # filter type None
    raw[:, 1:] = rgba.reshape(h, 4 * w)
    out = [_SIGNATURE, _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0))]
    if dpi:
        ppm = round(dpi * _INCH_PER_M)
        out.append(_chunk(b"pHYs", struct.pack(">IIB", ppm, ppm, 1)))
    for key, value in (text or {}).items():
        out.append(_chunk(b"tEXt", key.encode("latin-1") + b"\0" + value.encode("latin-1")))
    out += [_chunk(b"IDAT", zlib.compress(raw.tobytes(), level)), _chunk(b"IEND", b"")]
    return b"".join(out)


def save_png(fig, path: Path | str, dpi: float) -> Path:
    """Render the matplotlib figure ``fig`` at ``dpi`` with Agg and write it to ``path``
    (atomically), as ``fig.savefig(path, dpi=dpi)`` would draw it."""
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig.set_dpi(dpi)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    data = png_bytes(np.asarray(canvas.buffer_rgba()), dpi,
                     {"Software": f"Matplotlib version{matplotlib.__version__}, https://matplotlib.org/"})
    return write_bytes(path, data, force=True)


__all__ = ["png_bytes", "save_png"]
