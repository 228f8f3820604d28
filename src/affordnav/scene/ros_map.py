"""ROS map_server maps (YAML + PGM), the format Nav2 users have, read into a GridMap.

A cell is a wall when its occupancy probability exceeds ``occupied_thresh``; with
``negate: 0`` a pixel value p gives occupancy (255 - p) / 255. Unknown cells (between the two
thresholds) are treated as walls: a robot does not plan through space it has not seen.
Only ``mode: trinary`` (the default) and ``mode: scale`` are read; ``raw`` is refused.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from affordnav.errors import SceneError
from affordnav.inputs.files import read_input, read_input_text
from affordnav.scene.model import GridMap

MAX_CELLS = 4_000_000  # 2000 × 2000; larger maps are refused rather than exhausting memory
#: a PGM file larger than this is refused unread: room for a plain (P2) image of MAX_CELLS
#: pixels written as "255 " each, plus a header with comments
MAX_PGM_BYTES = 4 * MAX_CELLS + 65_536
#: a map_server YAML is a handful of short lines; anything larger is refused unread
MAX_YAML_BYTES = 64 * 1024


def load_ros_map(yaml_path: str | Path, *, as_written: str | None = None) -> GridMap:
    """Read a map_server YAML and its image. ``as_written`` is the reference kept in the scene."""
    # PyYAML loads only when a ROS map is read (a JSON or OWL scene with map rows needs none)
    from affordnav.inputs.yaml_safe import load_yaml, short_repr

    path = Path(yaml_path)
    name = str(path)
    text = read_input_text(path, limit=MAX_YAML_BYTES, what="ROS map YAML",
                           missing="ROS map YAML not found")
    try:
        meta = load_yaml(text, name)
    except SceneError as exc:
        raise SceneError(name, f"cannot read ROS map YAML: {exc.reason}") from None
    if not isinstance(meta, dict) or "image" not in meta:
        raise SceneError(name, "not a ROS map_server YAML (no 'image' key)")
    if not isinstance(meta["image"], str) or not meta["image"]:
        raise SceneError(name, "ROS map 'image' must be a file name")
    mode = meta.get("mode", "trinary")
    if mode not in ("trinary", "scale"):
        raise SceneError(name, f"ROS map mode {short_repr(mode)} is not supported "
                               "(use trinary or scale)")
    occupied = _threshold(meta, "occupied_thresh", 0.65, name)
    free = _threshold(meta, "free_thresh", 0.25, name)
    if free > occupied:
        raise SceneError(name, f"free_thresh {free} exceeds occupied_thresh {occupied}")
    negate = meta.get("negate", 0)
    if isinstance(negate, str | float) or negate not in (0, 1):
        raise SceneError(name, f"negate must be 0 or 1, got {short_repr(negate)}")
    image = path.parent / meta["image"]
    pixels = read_pgm(image)
    occupancy = pixels / 255.0 if negate else (255.0 - pixels) / 255.0
    walls = occupancy > occupied
    unknown = (occupancy >= free) & ~walls
    return GridMap(walls | unknown, ros_map=as_written if as_written is not None else name)


def _threshold(meta: dict[str, object], key: str, default: float, name: str) -> float:
    from affordnav.inputs.yaml_safe import short_repr

    value = meta.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int | float) or not 0.0 <= value <= 1.0:
        # (the comparison also refuses NaN)
        raise SceneError(name, f"{key} must be a number in [0, 1], got {short_repr(value)}")
    return float(value)


def read_pgm(path: Path) -> np.ndarray:
    """Read a binary (P5) or ASCII (P2) PGM with maxval ≤ 255 into a uint8-valued float array."""
    name = str(path)
    data = read_input(path, limit=MAX_PGM_BYTES, what="PGM image",
                      missing="PGM image of the ROS map not found")
    if data[:2] not in (b"P5", b"P2"):
        raise SceneError(name, "not a PGM image (expected P5 or P2)")
    tokens: list[bytes] = []
    pos = 0
    while len(tokens) < 4:
        while pos < len(data) and data[pos : pos + 1].isspace():
            pos += 1
        if pos < len(data) and data[pos : pos + 1] == b"#":
            while pos < len(data) and data[pos : pos + 1] not in (b"\n", b"\r"):
                pos += 1
            continue
        start = pos
        while pos < len(data) and not data[pos : pos + 1].isspace() and pos - start <= 16:
            pos += 1
        if pos - start > 16:
            raise SceneError(name, "not a PGM image (bad header numbers)")
        if start == pos:
            raise SceneError(name, "not a PGM image (truncated header)")
        tokens.append(data[start:pos])
    magic = tokens[0]
    if magic not in (b"P5", b"P2"):
        raise SceneError(name, "not a PGM image (expected P5 or P2)")
    if not all(t.isdigit() for t in tokens[1:4]):
        raise SceneError(name, "not a PGM image (bad header numbers)")
    width, height, maxval = (int(t) for t in tokens[1:4])  # at most 16 digits each
    if width <= 0 or height <= 0:
        raise SceneError(name, f"PGM image has an empty size {width}x{height}")
    if width * height > MAX_CELLS:
        raise SceneError(name, f"map {width}x{height} exceeds the limit of {MAX_CELLS} cells")
    if not 0 < maxval <= 255:
        raise SceneError(name, "only 8-bit PGM images are supported")
    if magic == b"P5":
        body = data[pos + 1 : pos + 1 + width * height]
        if len(body) != width * height:
            raise SceneError(name, f"PGM image is truncated (expected {width}x{height} pixels)")
        values = np.frombuffer(body, dtype=np.uint8).astype(float)
    else:
        values = _plain_raster(data[pos:], maxval, name)
        if len(values) != width * height:
            raise SceneError(name, f"PGM image is truncated (expected {width}x{height} pixels)")
    if values.size and values.max() > maxval:
        raise SceneError(name, f"PGM image has a pixel value above its maxval {maxval}")
    return values.reshape(height, width) * (255.0 / maxval)


def _plain_raster(raster: bytes, maxval: int, name: str) -> np.ndarray:
    """The pixel values of a P2 body: decimal numbers separated by white space.

    A value is at most three digits (maxval ≤ 255); a longer digit run is refused before any
    conversion, so a 5 000-digit "pixel" cannot reach Python's int-string limit. The body is
    checked and converted in whole-array steps; a body that fails a check is read again token
    by token (:func:`_plain_raster_tokens`) so the error is the one for its first bad token.
    """
    codes = np.frombuffer(raster, dtype=np.uint8)
    digit = (codes >= ord("0")) & (codes <= ord("9"))
    space = np.isin(codes, _PGM_SPACE)
    nonzero = digit & (codes != ord("0"))
    # a nonzero digit followed by three more digits: a value of four significant digits
    too_long = nonzero[:-3] & digit[1:-2] & digit[2:-1] & digit[3:]
    if not (digit | space).all() or too_long.any():
        return _plain_raster_tokens(raster, maxval, name)
    count = int(np.count_nonzero(digit[1:] & ~digit[:-1])) + int(digit[:1].sum())
    if count == 0:
        return np.zeros(0, dtype=float)
    values = np.fromstring(raster, dtype=np.int64, sep=" ")
    if values.size != count:  # (cannot happen for digits and white space; stay exact)
        return _plain_raster_tokens(raster, maxval, name)
    return values.astype(float)


#: the bytes ``bytes.split()`` splits on (ASCII white space)
_PGM_SPACE = np.frombuffer(b" \t\n\r\x0b\x0c", dtype=np.uint8)


def _plain_raster_tokens(raster: bytes, maxval: int, name: str) -> np.ndarray:
    """:func:`_plain_raster` one token at a time: the first bad token names the error."""
    tokens = raster.split()
    for t in tokens:
        if not t.isdigit():
            raise SceneError(name, "PGM image has a non-numeric pixel")
        if len(t.lstrip(b"0")) > 3:
            raise SceneError(name, f"PGM image has a pixel value above its maxval {maxval}")
    return np.array([int(t) for t in tokens], dtype=float)


def write_ros_map(grid: GridMap, yaml_path: str | Path, resolution: float = 0.05) -> None:
    """Write ``grid`` as a map_server pair (``<name>.yaml`` + ``<name>.pgm``): walls black."""
    from affordnav.writing.atomic import atomic_write_bytes

    path = Path(yaml_path)
    pgm = path.with_suffix(".pgm")
    pixels = np.where(grid.walls, 0, 254).astype(np.uint8)
    header = f"P5\n{grid.width} {grid.height}\n255\n".encode("ascii")
    atomic_write_bytes(pgm, header + pixels.tobytes())
    text = (
        f"image: {pgm.name}\nmode: trinary\nresolution: {resolution}\n"
        "origin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n"
    )
    atomic_write_bytes(path, text.encode("utf-8"))
