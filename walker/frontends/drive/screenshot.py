"""A screenshot of the X display (``xwd -root``), for ``walker drive --screenshot``.

The passive MuJoCo viewer renders on its own thread and offers no read-back of its
frames, so the drive grabs the X root window instead: ``xwd`` (Debian's ``x11-apps``)
writes it in the X Window Dump format, which :func:`read_xwd` decodes (ZPixmap of
24 or 32 bits per pixel, what Xvfb's 24-bit screens give) and imageio writes as PNG.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np

from walker.errors import WalkerError

_HEADER_FIELDS = 25
_ZPIXMAP = 2


def _shift(mask: int) -> int:
    return (mask & -mask).bit_length() - 1


def read_xwd(blob: bytes) -> np.ndarray:
    """An X Window Dump as an RGB image, shape (height, width, 3), uint8.

    Raises:
        WalkerError: Not a ZPixmap dump of 24 or 32 bits per pixel.
    """
    header = np.frombuffer(blob[: 4 * _HEADER_FIELDS], dtype=">u4").astype(np.int64)
    header_size, _, pixmap_format, _, width, height = header[:6]
    byte_order, bits_per_pixel, bytes_per_line = header[7], header[11], header[12]
    red, green, blue = header[14], header[15], header[16]
    ncolors = header[19]
    if pixmap_format != _ZPIXMAP or bits_per_pixel not in (24, 32):
        raise WalkerError(
            f"screenshot: xwd gave format {pixmap_format} at {bits_per_pixel} bits per pixel; "
            "expected a 24- or 32-bit ZPixmap"
        )
    start = int(header_size + 12 * ncolors)
    size = int(bits_per_pixel) // 8
    rows = np.frombuffer(blob[start : start + int(height * bytes_per_line)], dtype=np.uint8)
    pixels = rows.reshape(int(height), int(bytes_per_line))[:, : size * int(width)]
    octets = pixels.reshape(int(height), int(width), size).astype(np.int64)
    if byte_order == 0:  # LSBFirst: the first byte is the least significant
        octets = octets[..., ::-1]
    values = np.zeros((int(height), int(width)), dtype=np.int64)
    for i in range(size):
        values = (values << 8) | octets[..., i]
    channels = [(values & int(m)) >> _shift(int(m)) for m in (red, green, blue)]
    return np.stack(channels, axis=-1).astype(np.uint8)


def grab_screen(path: Path) -> Path:
    """Write the X display (``$DISPLAY``) as a PNG.

    The black screen around the viewer's window is cropped off.

    Raises:
        WalkerError: No display, no ``xwd``, or it failed.
    """
    if not os.environ.get("DISPLAY"):
        raise WalkerError("screenshot: no X display ($DISPLAY is not set)")
    xwd = shutil.which("xwd")
    if xwd is None:
        raise WalkerError("screenshot: needs xwd (Debian package x11-apps)")
    done = subprocess.run([xwd, "-root", "-silent"], capture_output=True, timeout=30, check=False)
    if done.returncode != 0:
        message = done.stderr.decode(errors="replace").strip()
        raise WalkerError(f"screenshot: xwd failed: {message}")
    import imageio.v3 as iio

    iio.imwrite(path, crop_black(read_xwd(done.stdout)))
    return path


def crop_black(image: np.ndarray) -> np.ndarray:
    """The image without its all-black border (the screen around the viewer's window)."""
    lit = image.max(axis=-1) > 0
    rows, cols = np.flatnonzero(lit.any(axis=1)), np.flatnonzero(lit.any(axis=0))
    if rows.size == 0:
        return image
    return image[rows[0] : rows[-1] + 1, cols[0] : cols[-1] + 1]
