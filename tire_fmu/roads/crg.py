"""OpenCRG roads (ASAM OpenCRG 1.2): read ``.crg`` files and evaluate z at road (u, v) and world (x, y).

An OpenCRG file is a regular grid of heights z(u, v) [m] along a reference line: u [m] the distance along it
(constant increment), v [m] the lateral offset (left positive; long sections at constant v, equidistant or at
explicit positions).  The reference line is straight (a start heading) or curved (a heading channel phi [rad]
per u, integrated to x, y), and may carry a slope channel (dz/du [1], integrated to a z of the line) and a
banking channel (dz/dv [1], added as bank * v).  Data sections are ASCII (fixed columns, ``LRFI``: 10
characters per value, ``LDFI``: 20) or binary (big-endian IEEE floats, ``KRBI``/``LRBI`` 4 bytes, ``KDBI``/
``LDBI`` 8 bytes); a ``$ROAD_CRG_FILE`` block includes another file.

The evaluation follows the ASAM reference C API (OpenCRG 1.2.0, ``c-api/baselib``), so that a road gives here
what it gives in the tools that link that API; its choices, mirrored here (our reading of the C sources):

- the heights are held in single precision (float32), as the C API stores them, and interpolated bilinearly
  in double precision; u beyond the grid clamps the cell, v beyond it too;
- a ``*missing*`` value (NaN) is filled by the modifier ``GRID_NAN_MODE`` (default 2: the last valid value in
  the cross section, from the right, then from the left), ``GRID_NAN_OFFSET`` added to the first copy;
- the border modes ``BORDER_MODE_U``/``_V`` (0: no value (NaN here), 1: zero, 2: keep the border value
  (default), 3: repeat, 4: reflect) with ``BORDER_OFFSET_U``/``_V`` and ``BORDER_SMOOTH_UBEG``/``_UEND``;
- the curved reference line by Euler steps x_{i+1} = x_i + du cos(phi_{i+1}) (forward, or backward and
  forward blended when the end x, y are given), the first phi being the header's start phi;
- (x, y) -> (u, v): the nearest reference-line point of every tenth (and the last), then walk to the interval
  whose end normals bracket the point (no search history: the C API's history only speeds this up);
- the default modifiers of a data set (without a ``$ROAD_CRG_MODS`` block): NaNs filled with the last value
  and the road moved so that the reference point (u_start, v = 0) lies at x = y = z = 0 with heading 0
  (``REFPOINT_X/Y/Z/PHI = 0``); a ``$ROAD_CRG_MODS`` block replaces them (an empty one: no modifier at all).

Everything is SI: u, v, x, y, z in metres, phi in radians, slope and banking in m/m.
"""

from __future__ import annotations

import difflib
import functools
import math
import re
from pathlib import Path

import numpy as np

from .profiles import ROAD_TYPES, GridProfile, RoadError

#: border modes (ASAM OpenCRG 1.2, options BORDER_MODE_U/V)
BORDER_NONE, BORDER_ZERO, BORDER_KEEP, BORDER_REPEAT, BORDER_REFLECT = 0, 1, 2, 3, 4
#: the packaged sample roads (ASAM OpenCRG, Apache-2.0; see data/NOTICE)
DATA_DIR = Path(__file__).resolve().parent / "data"

_HEADER_KEYS = {
    "reference_line_start_u", "reference_line_start_x", "reference_line_start_y", "reference_line_start_z",
    "reference_line_start_phi", "reference_line_start_b", "reference_line_start_s", "reference_line_end_u",
    "reference_line_end_x", "reference_line_end_y", "reference_line_end_z", "reference_line_end_phi",
    "reference_line_end_b", "reference_line_end_s", "reference_line_increment", "long_section_v_right",
    "long_section_v_left", "long_section_v_increment", "reference_line_offset_x", "reference_line_offset_y",
    "reference_line_offset_z", "reference_line_offset_phi", "reference_line_start_lon",
    "reference_line_start_lat", "reference_line_start_alt", "reference_line_end_lon", "reference_line_end_lat",
    "reference_line_end_alt"}
_OPTION_KEYS = {
    "border_mode_u", "border_offset_u", "border_mode_v", "border_offset_v", "border_smooth_ubeg",
    "border_smooth_uend", "refline_continuation", "refline_search_far", "refline_search_close",
    "refline_search_u", "refline_search_ufrac", "warn_msgs", "warn_curv_local", "warn_curv_global", "log_msgs",
    "log_eval", "log_eval_freq", "log_hist", "log_hist_freq", "log_stat", "log_stat_freq", "check_eps",
    "check_inc", "check_tol"}
_MODIFIER_KEYS = {
    "scale_z_grid", "scale_slope", "scale_banking", "scale_length", "scale_width", "scale_curvature",
    "grid_nan_mode", "grid_nan_offset", "refline_rotcenter_x", "refline_rotcenter_y", "refline_offset_phi",
    "refline_offset_x", "refline_offset_y", "refline_offset_z", "refpoint_u_fraction", "refpoint_u_offset",
    "refpoint_u", "refpoint_v_fraction", "refpoint_v_offset", "refpoint_v", "refpoint_x", "refpoint_y",
    "refpoint_z", "refpoint_phi"}
_INT_KEYS = {"border_mode_u", "border_mode_v", "refline_continuation", "grid_nan_mode", "warn_msgs",
             "warn_curv_local", "warn_curv_global", "log_msgs", "log_eval", "log_eval_freq", "log_hist",
             "log_hist_freq", "log_stat", "log_stat_freq"}
#: the C API's default modifiers of a new data set (crgOptionSetDefaultModifiers)
DEFAULT_MODIFIERS = {"grid_nan_mode": 2, "refpoint_x": 0.0, "refpoint_y": 0.0, "refpoint_z": 0.0,
                     "refpoint_phi": 0.0}
_NUMBER = re.compile(r"\s*[+-]?(\d+\.?\d*|\.\d+)([eEdD][+-]?\d+)?")
_MAX_BORDER_ERROR = 1.0e-8      # the C API's tolerance at the v borders of an explicit v grid [m]
#: the world grid of a curved road reaches this far beyond the road [m] (then held): a run-in of 2 m before it
MARGIN = 2.5


class CrgError(RoadError):
    """A malformed OpenCRG file (the message names the file, the line and what is wrong)."""


def _leading_float(text: str) -> float:
    """C ``atof``: the number at the start of ``text`` (0.0 if none); a Fortran ``D`` exponent is read as E."""
    m = _NUMBER.match(text)
    return float(m.group(0).replace("d", "e").replace("D", "e")) if m else 0.0


class _Header:
    """What the header of a file (and its includes) defines: the raw material of :class:`CrgRoad`."""

    def __init__(self):
        self.values: dict[str, float] = {}
        self.options: dict[str, float] | None = None
        self.modifiers: dict[str, float] | None = None
        self.channels: list[tuple[str, float | None]] = []   # (kind, v or section number) in record order
        self.v_kind: str | None = None                        # "pos" (at v = ...) or "index" (long section N)
        self.format: str | None = None
        self.data: bytes | None = None
        self.path: Path | None = None
        self.data_line = 0


def _section_of(line: str) -> str | None:
    """The section a ``$`` line opens (None for an end/other ``$`` line)."""
    tag = line.split("!")[0].strip().upper()
    for name in ("$ROAD_CRG_MODS", "$ROAD_CRG_OPTS", "$ROAD_CRG_FILE", "$ROAD_CRG", "$CT", "$KD_DEFINITION"):
        if tag.startswith(name):
            return name
    return "$$$$" if tag.startswith("$$$$") else None


def _assignment(path, lineno: int, line: str, known: set[str], what: str) -> tuple[str, float]:
    """(key, value) of a ``key = value ! comment`` line of a header block; unknown keys name the closest one."""
    text = line.split("!")[0]
    key, eq, value = text.partition("=")
    key = key.strip().lower()
    if not eq:
        raise CrgError(f"{path}: line {lineno}: {what} entry {text.strip()!r} is not 'NAME = value'")
    if key not in known:
        close = difflib.get_close_matches(key, sorted(known), n=1)
        hint = f" (did you mean {close[0].upper()!r}?)" if close else ""
        raise CrgError(f"{path}: line {lineno}: unknown {what} entry {key.upper()!r}{hint}")
    if not _NUMBER.match(value):
        raise CrgError(f"{path}: line {lineno}: {key.upper()} = {value.strip()!r} is not a number")
    number = _leading_float(value)
    return key, float(int(number)) if key in _INT_KEYS else number


def _channel(path, lineno: int, line: str) -> tuple[str, float | None, str | None]:
    """(kind, v or number, v_kind) of a ``D:`` channel definition of the $KD_DEFINITION block."""
    body = line.split("!")[0][line.upper().index("D:") + 2:]
    low = body.lower()
    if "long section" in low:
        rest = body[low.index("long section") + len("long section"):]
        at_v = re.match(r"\s*at\s+v\s*=", rest, re.I)
        name, _, unit = (rest[at_v.end():] if at_v else rest).partition(",")
        if unit.strip()[:1] != "m":
            raise CrgError(f"{path}: line {lineno}: long section {line.strip()!r} must have the unit m")
        if not _NUMBER.match(name):
            raise CrgError(f"{path}: line {lineno}: long section {line.strip()!r}: no v position / number")
        return "z", _leading_float(name), "pos" if at_v else "index"
    if "reference line" in low:
        rest = low[low.index("reference line") + len("reference line"):]
        name, _, unit = rest.partition(",")
        kinds = {"phi": "rad", "banking": "m/m", "slope": "m/m", "u": "m", "x": "m", "y": "m"}
        kind = name.strip()
        if kind not in kinds:
            raise CrgError(f"{path}: line {lineno}: unknown reference line channel {name.strip()!r} "
                           f"(known: {', '.join(kinds)})")
        if unit.strip()[:len(kinds[kind])] != kinds[kind]:
            raise CrgError(f"{path}: line {lineno}: reference line {kind} must have the unit {kinds[kind]}, "
                           f"got {unit.strip()!r}")
        if kind in ("x", "y"):
            raise CrgError(f"{path}: line {lineno}: reference line x/y channels are not supported "
                           "(give the heading channel phi)")
        return kind, None, None
    raise CrgError(f"{path}: line {lineno}: unknown channel definition {line.strip()!r}")


def _read_header(path: Path, hdr: _Header, level: int) -> None:
    """Parse the header of ``path`` into ``hdr`` (options/modifiers of an include only where the top file
    defines none, as the C API does); stops at the data section."""
    if not path.is_file():
        raise CrgError(f"OpenCRG file {str(path)!r} does not exist")
    raw = path.read_bytes()
    pos, lineno, section, include = 0, 0, None, []
    while pos < len(raw):
        end = raw.find(b"\n", pos)
        end = len(raw) if end < 0 else end
        line = raw[pos:end].decode("latin-1").rstrip("\r")
        lineno, pos = lineno + 1, end + 1
        if line.startswith("$"):
            if section == "$ROAD_CRG_FILE":
                _include(path, lineno, include, hdr, level)
            section = _section_of(line)
            if section == "$$$$":
                if hdr.format is None:
                    raise CrgError(f"{path}: line {lineno}: data section without a '#:' format line")
                while pos < len(raw) and raw[pos:pos + 1] in (b"\n", b"\r"):
                    pos += 1                         # the C reader skips the line breaks after the $$$$ line
                hdr.data, hdr.path, hdr.data_line = raw[pos:], path, lineno + 1
                return
            if section == "$ROAD_CRG_OPTS" and (level == 0 or hdr.options is None):
                hdr.options = {"_level": level}
            if section == "$ROAD_CRG_MODS" and (level == 0 or hdr.modifiers is None):
                hdr.modifiers = {"_level": level}
            continue
        if section == "$CT" or not line.strip() or line.lstrip().startswith("*") or section is None:
            continue
        if section == "$ROAD_CRG_FILE":
            name = line.split("!")[0].strip()
            if name:
                include.append(name)
        elif section == "$ROAD_CRG":
            key, value = _assignment(path, lineno, line, _HEADER_KEYS, "$ROAD_CRG")
            hdr.values[key] = value
        elif section in ("$ROAD_CRG_OPTS", "$ROAD_CRG_MODS"):
            opts = section == "$ROAD_CRG_OPTS"
            key, value = _assignment(path, lineno, line, _OPTION_KEYS if opts else _MODIFIER_KEYS, section)
            block = hdr.options if opts else hdr.modifiers
            if block["_level"] == level:
                block[key] = value
        elif section == "$KD_DEFINITION":
            _definition(path, lineno, line, hdr)
    if section == "$ROAD_CRG_FILE":
        _include(path, lineno, include, hdr, level)


def _definition(path: Path, lineno: int, line: str, hdr: _Header) -> None:
    """One line of the $KD_DEFINITION block (``#:`` format, ``U:`` virtual channel, ``D:`` channel)."""
    tag = line.strip()[:2].upper()
    if tag == "#:":
        fmt = line.strip()[2:6].upper()
        if len(fmt) < 3 or not ("F" in fmt or "B" in fmt):
            raise CrgError(f"{path}: line {lineno}: data format {line.strip()!r}: expected e.g. '#:LRFI' "
                           "(ASCII) or '#:KRBI' (binary)")
        hdr.format = fmt
    elif tag == "D:":
        kind, value, v_kind = _channel(path, lineno, line)
        if v_kind is not None:
            if hdr.v_kind not in (None, v_kind):
                raise CrgError(f"{path}: line {lineno}: long sections mix 'at v =' positions and numbers")
            hdr.v_kind = v_kind
        hdr.channels.append((kind, value))
    elif tag != "U:":
        raise CrgError(f"{path}: line {lineno}: $KD_DEFINITION line {line.strip()!r} is not '#:', 'U:' or 'D:'")


def _include(path: Path, lineno: int, names: list[str], hdr: _Header, level: int) -> None:
    """Read the file a $ROAD_CRG_FILE block names (its lines joined; relative to the including file's folder,
    else to the working directory)."""
    if not names:
        raise CrgError(f"{path}: line {lineno}: $ROAD_CRG_FILE block names no file")
    name = "".join(names)
    target = Path(name)
    if not target.is_absolute() and (path.parent / target).is_file():
        target = path.parent / target
    if not target.is_file():
        raise CrgError(f"{path}: line {lineno}: included OpenCRG file {name!r} does not exist")
    if level > 8:
        raise CrgError(f"{path}: line {lineno}: includes nested deeper than 8 levels")
    names.clear()
    _read_header(target, hdr, level + 1)


def _ascii_value(text: str) -> float:
    """One fixed-width ASCII value as the C reader decodes it: ``**unused**`` is 0, other non-numbers NaN."""
    if text.strip(" 0123456789+-.eEdD"):
        return 0.0 if text == "**unused**" else math.nan
    return _leading_float(text)


def _records(hdr: _Header) -> np.ndarray:
    """The data records (n_records, n_channels) [float64] of the data section (NaN for missing values)."""
    fmt, nch, data = hdr.format, len(hdr.channels), hdr.data
    double, binary, long_ = "D" in fmt, "F" not in fmt, fmt[0] == "L"
    width = (8 if double else 4) if binary else (20 if double else 10)
    size = width * nch
    if long_:
        size = -(-size // 80) * 80                         # long records fill whole 80-character lines
    if nch == 0:
        raise CrgError(f"{hdr.path}: no data channels defined ($KD_DEFINITION has no 'D:' lines)")
    if binary:
        n = len(data) // size
        if n < 2:
            raise CrgError(f"{hdr.path}: line {hdr.data_line}: binary data section holds {n} records of "
                           f"{size} bytes, at least 2 needed")
        rec = np.frombuffer(data[:n * size], dtype=np.uint8).reshape(n, size)[:, :width * nch]
        words = np.ascontiguousarray(rec).view(">f8" if double else ">f4").reshape(n, nch)
        with np.errstate(invalid="ignore"):
            values = words.astype(np.float64)
        if not double:                                    # the C reader's quiet-NaN test on the raw bits
            bits = np.ascontiguousarray(rec).view(">u4").reshape(n, nch)
            values[(bits & 0x7FC00000) >= 0x7FC00000] = np.nan
        return values
    text = data.decode("latin-1")
    if not long_:                                        # compact: one stream of values, line breaks ignored
        text = text.replace("\r", "").replace("\n", "")
        n = len(text) // size
        rows = [text[k * size:(k + 1) * size] for k in range(n)]
    else:
        lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
        per, rows, i = size // 80, [], 0
        while i < len(lines):
            if not lines[i].strip():
                i += 1
                continue
            group = lines[i:i + per]
            row = "".join(ln.ljust(80)[:80] if k < len(group) - 1 else ln for k, ln in enumerate(group))
            if len(row.rstrip()) <= width * (nch - 1):
                raise CrgError(f"{hdr.path}: line {hdr.data_line + i}: data record has {len(row.rstrip())} "
                               f"characters, expected {width * nch} ({nch} values of {width} characters)")
            rows.append(row.ljust(width * nch))
            i += per
    out = [[_ascii_value(row[k * width:(k + 1) * width]) for k in range(nch)] for row in rows]
    if len(out) < 2:
        raise CrgError(f"{hdr.path}: line {hdr.data_line}: the data section holds {len(out)} records, "
                       "at least 2 needed")
    return np.asarray(out, dtype=np.float64)


def _fill_nans(z: np.ndarray, mode: int, offset: float) -> None:
    """The C API's NaN handling of the grid z[v, u] (float32, in place; crgLoaderHandleNaNs): mode 1 sets
    NaNs to ``offset``; mode 2 copies the value on the right (lower v), then fills the leftover leading NaNs
    from the left; the offset is added to the first copied value only (a flag the C code carries on)."""
    if mode == 0 or not np.isnan(z).any():
        return
    off = np.float32(offset)
    cols = range(z.shape[1]) if offset != 0.0 else np.flatnonzero(np.isnan(z).any(axis=0))
    applied = False
    nv = z.shape[0]
    for i in cols:
        col = z[:, i]
        for v in range(1, nv):                           # right to left
            if np.isnan(col[v]):
                if mode == 1:
                    col[v] = off
                elif mode == 2:
                    col[v] = col[v - 1]
                    if not np.isnan(col[v]) and not applied:
                        col[v] += off
                        applied = True
        applied = False
        for v in range(nv - 1, 0, -1):                   # left to right: the NaNs left at the right border
            if np.isnan(col[v - 1]) and not np.isnan(col[v]):
                if mode == 1:
                    col[v - 1] = off
                elif mode == 2:
                    col[v - 1] = col[v]
                    if not applied:
                        col[v - 1] += off
                        applied = True


def _rotate(x, y, cx: float, cy: float, angle: float):
    """Rotate points (x, y) [m] about (cx, cy) by ``angle`` [rad] (the C API's polar form)."""
    dx, dy = np.asarray(x, float) - cx, np.asarray(y, float) - cy
    ang, dist = np.arctan2(dy, dx) + angle, np.sqrt(dx * dx + dy * dy)
    return cx + dist * np.cos(ang), cy + dist * np.sin(ang)


class CrgRoad:
    """An OpenCRG road: the grid, its reference line, options and modifiers applied (see the module text).

    Attributes (SI): ``u0``, ``u1``, ``du`` [m] the u grid (``nu`` points); ``v`` [m] (nv,) the long sections'
    positions (``v_first``/``v_last`` [m] the borders the C API evaluates against, the header's
    LONG_SECTION_V_RIGHT/LEFT for explicit positions); ``z`` [m] float32 (nv, nu), ``z_mean`` [m] added to it;
    ``x``, ``y`` [m] (nu,) the reference line; ``phi`` [rad] (nu,) or None; ``refz`` [m] (nu,) or None;
    ``bank`` [1] (nu,) or None; ``options`` and ``modifiers`` (dict, lower-case names).
    """

    def __init__(self, hdr: _Header, records: np.ndarray):
        h = hdr.values
        self.path = hdr.path
        self.u0, self.du = h.get("reference_line_start_u", 0.0), h.get("reference_line_increment", 0.01)
        if not self.du > 1e-6:
            raise CrgError(f"{self.path}: REFERENCE_LINE_INCREMENT = {self.du!r} m must be > 1e-6 m")
        self.nu = len(records)
        self.u1 = self.u0 + self.du * (self.nu - 1)
        self.x0, self.y0 = h.get("reference_line_start_x", 0.0), h.get("reference_line_start_y", 0.0)
        self.x1, self.y1 = h.get("reference_line_end_x", 0.0), h.get("reference_line_end_y", 0.0)
        self.def_xyend = "reference_line_end_x" in h and "reference_line_end_y" in h
        self.phi_first, self.phi_last = h.get("reference_line_start_phi", 0.0), h.get("reference_line_end_phi", 0.0)
        self.bank_first, self.slope_first = h.get("reference_line_start_b", 0.0), h.get("reference_line_start_s", 0.0)
        self.refz_first, self.refz_last = h.get("reference_line_start_z", 0.0), h.get("reference_line_end_z", 0.0)
        self.def_zstart, self.def_zend = "reference_line_start_z" in h, "reference_line_end_z" in h
        self.has_bank = self.bank_first != 0.0 or h.get("reference_line_end_b", 0.0) != 0.0
        cols = {kind: k for k, (kind, _) in enumerate(hdr.channels) if kind != "z"}
        for kind, k in cols.items():                      # the first heading is the header's (replaced below)
            bad = np.flatnonzero(np.isnan(records[1 if kind == "phi" else 0:, k]))
            if len(bad):
                raise CrgError(f"{hdr.path}: data record {int(bad[0]) + (2 if kind == 'phi' else 1)}: reference "
                               f"line {kind} is missing (NaN); a damaged file? (binary data shifted, "
                               f"{len(hdr.data)} bytes after the '$$$$' line)")
        self.phi = records[:, cols["phi"]].copy() if "phi" in cols else None
        if self.phi is not None:
            self.phi[0] = self.phi_first                  # the C reader takes the first heading from the header
        self.bank = records[:, cols["banking"]].copy() if "banking" in cols else None
        self.has_bank = self.has_bank or self.bank is not None
        self.slope = records[:, cols["slope"]].copy() if "slope" in cols else None
        self._long_sections(hdr, records)
        self.options = {"border_mode_u": BORDER_KEEP, "border_mode_v": BORDER_KEEP}
        self.options.update({k: v for k, v in (hdr.options or {}).items() if k != "_level"})
        self.modifiers = dict(DEFAULT_MODIFIERS) if hdr.modifiers is None else \
            {k: v for k, v in hdr.modifiers.items() if k != "_level"}
        for key in ("border_mode_u", "border_mode_v"):
            if self.options[key] not in range(5):
                raise CrgError(f"{self.path}: {key.upper()} = {self.options[key]:g} must be 0..4 (0 none, "
                               "1 zero, 2 keep, 3 repeat, 4 reflect)")
        self._check_modifiers()
        self.z_mean = 0.0
        self._apply_scaling()
        self._prepare()
        self._transform()

    def _long_sections(self, hdr: _Header, records: np.ndarray) -> None:
        """The v grid and the z grid (float32, sorted by v) from the long-section channels."""
        h, path = hdr.values, self.path
        zcols = [(value, k) for k, (kind, value) in enumerate(hdr.channels) if kind == "z"]
        if len(zcols) < 2:
            raise CrgError(f"{path}: {len(zcols)} long section(s) defined, at least 2 needed")
        zcols.sort(key=lambda t: t[0])
        pos = np.array([p for p, _ in zcols])
        self.z = np.ascontiguousarray(records[:, [k for _, k in zcols]].T.astype(np.float32))
        self.v_first, self.v_last = h.get("long_section_v_right", 0.0), h.get("long_section_v_left", 0.0)
        self.v_equidistant = hdr.v_kind == "index"
        if self.v_equidistant:
            if not np.array_equal(pos, np.arange(1, len(pos) + 1)):
                raise CrgError(f"{path}: long sections numbered {pos.tolist()[:6]}..., expected 1, 2, ..., "
                               f"{len(pos)}")
            self.v_inc = h.get("long_section_v_increment", 0.01)
            if not self.v_inc > 1e-6:
                raise CrgError(f"{path}: LONG_SECTION_V_INCREMENT = {self.v_inc!r} m must be > 1e-6 m")
            self.v = self.v_first + self.v_inc * np.arange(len(pos))
        else:
            dv = np.diff(pos)
            if dv.min() < 1e-6:
                raise CrgError(f"{path}: long sections at v = {pos.tolist()}: spacing below 1e-6 m")
            if (dv.max() - dv.min()) / dv.min() < 1e-3:
                self.v_first = float(pos[0])
            self.v = pos

    def _check_modifiers(self) -> None:
        """Complete and check the modifiers as the C API's crgCheckMods does: a reference point without its u or
        v defaults to the fractions 0 (the start of the right border, v = LONG_SECTION_V_RIGHT), and its
        position, offsets and heading to 0; offsets of the reference line default to 0."""
        m, path = self.modifiers, self.path
        for key in ("scale_length", "scale_width"):
            if key in m and m[key] <= 0.0:
                raise CrgError(f"{path}: modifier {key.upper()} = {m[key]!r} must be > 0")
        if "grid_nan_offset" in m:
            m.setdefault("grid_nan_mode", 2)
            if m["grid_nan_mode"] == 0:
                raise CrgError(f"{path}: GRID_NAN_OFFSET needs GRID_NAN_MODE 1 or 2, not 0 (NaNs kept)")
        by_offset = [k for k in ("refline_offset_phi", "refline_offset_x", "refline_offset_y", "refline_offset_z")
                     if k in m]
        by_point = [k for k in ("refpoint_u_fraction", "refpoint_u", "refpoint_v_fraction", "refpoint_v",
                                "refpoint_x", "refpoint_y", "refpoint_z", "refpoint_phi") if k in m]
        if by_offset and by_point:
            raise CrgError(f"{path}: modifiers move the road both by offset ({', '.join(by_offset).upper()}) and "
                           f"by reference point ({', '.join(by_point).upper()}); give one of the two")
        if by_offset:
            for k in ("refline_offset_phi", "refline_offset_x", "refline_offset_y", "refline_offset_z"):
                m.setdefault(k, 0.0)
        if by_point:
            for axis in ("u", "v"):
                if f"refpoint_{axis}_fraction" in m and f"refpoint_{axis}" in m:
                    raise CrgError(f"{path}: REFPOINT_{axis.upper()} and REFPOINT_{axis.upper()}_FRACTION both "
                                   "given; give one")
                if f"refpoint_{axis}" not in m:
                    m.setdefault(f"refpoint_{axis}_fraction", 0.0)
            for k in ("refpoint_u_offset", "refpoint_v_offset", "refpoint_x", "refpoint_y", "refpoint_z",
                      "refpoint_phi"):
                m.setdefault(k, 0.0)

    def _apply_scaling(self) -> None:
        """The scaling modifiers and the NaN filling (crgDataSetModifiersApply, before the transformation)."""
        m = self.modifiers
        if "scale_z_grid" in m:
            self.z *= np.float32(m["scale_z_grid"])
        if "scale_slope" in m:
            self.slope_first *= m["scale_slope"]
            if self.slope is not None:
                self.slope *= m["scale_slope"]
            self.def_zend = False
        if "scale_banking" in m:
            self.bank_first *= m["scale_banking"]
            if self.bank is not None:
                self.bank *= m["scale_banking"]
        if "scale_length" in m:
            self.du *= m["scale_length"]
            self.u1 = self.u0 + self.du * (self.nu - 1)
            self.def_xyend = self.def_zend = False
        if "scale_width" in m:
            self.v = self.v * m["scale_width"]
            self.v_first *= m["scale_width"]
            self.v_last *= m["scale_width"]
            if self.v_equidistant:
                self.v_inc *= m["scale_width"]
        if "scale_curvature" in m and self.phi is not None:
            self.phi[1:] = self.phi_first + m["scale_curvature"] * (self.phi[1:] - self.phi_first)
            self.phi_last = float(self.phi[-1])
            self.def_xyend = False
        if "grid_nan_mode" in m:
            mode = int(m["grid_nan_mode"])
            if mode not in (0, 1, 2):
                raise CrgError(f"{self.path}: GRID_NAN_MODE = {mode} must be 0, 1 or 2")
            _fill_nans(self.z, mode, m.get("grid_nan_offset", 0.0) if mode else 0.0)

    # ---- preparation (crgLoaderPrepareData) --------------------------------------------------------------
    def _prepare(self) -> None:
        """The reference line x, y (from phi), its z (from slope), and the closed-track utility data."""
        n, du = self.nu, self.du
        if self.phi is None:                              # straight line at the start heading
            i = np.arange(n)
            self.x = self.x0 + i * du * math.cos(self.phi_first)
            self.y = self.y0 + i * du * math.sin(self.phi_first)
            if not self.def_xyend:
                self.x1, self.y1 = float(self.x[-1]), float(self.y[-1])
        elif self.def_xyend:                              # backward from the end, then blended forward
            x, y = np.empty(n), np.empty(n)
            x[-1], y[-1] = self.x1, self.y1
            for i in range(n - 1, 0, -1):
                x[i - 1] = x[i] - du * math.cos(self.phi[i])
                y[i - 1] = y[i] - du * math.sin(self.phi[i])
            x[0], y[0] = self.x0, self.y0
            for i in range(n - 1):
                f = (i + 1) / (n - 1)
                x[i + 1] = (1.0 - f) * (x[i] + du * math.cos(self.phi[i + 1])) + f * x[i + 1]
                y[i + 1] = (1.0 - f) * (y[i] + du * math.sin(self.phi[i + 1])) + f * y[i + 1]
            self.x, self.y = x, y
        else:                                             # Euler steps forward
            x, y = np.empty(n), np.empty(n)
            x[0], y[0] = self.x0, self.y0
            for i in range(n - 1):
                x[i + 1] = x[i] + du * math.cos(self.phi[i + 1])
                y[i + 1] = y[i] + du * math.sin(self.phi[i + 1])
            self.x, self.y = x, y
            self.x1, self.y1 = float(x[-1]), float(y[-1])
        self._prepare_refz()
        self._closed_track()

    def _prepare_refz(self) -> None:
        """z of the reference line [m] from the slope (channel or constant start slope); None if neither."""
        n, du = self.nu, self.du
        self.refz = None
        if self.slope is None and self.slope_first == 0.0:
            return
        slope = self.slope if self.slope is not None else np.full(n, self.slope_first)
        z = np.empty(n)
        if self.def_zend:                                 # backward from the end z, then blended forward
            z[-1] = self.refz_last
            for i in range(n - 1, 0, -1):
                z[i - 1] = z[i] - slope[i] * du
            z[0] = self.refz_first
            for i in range(n - 2):
                f = i / (n - 1)
                z[i + 1] = (1.0 - f) * (z[i] + slope[i + 1] * du) + f * z[i + 1]
        else:
            z[0] = self.refz_first
            for i in range(n - 1):
                z[i + 1] = z[i] + slope[i + 1] * du
            self.refz_last = float(z[-1])
        self.refz = z

    def _closed_track(self) -> None:
        """Whether the reference line may be closed (crgCalcUtilityData): the end headings within 60 deg and
        the ends facing each other; then the u range [u_close_min, u_close_max] of the closed line."""
        self.closed, self.u_close_min, self.u_close_max = False, self.u0, self.u1
        m1, m2 = math.cos(self.phi_first), math.sin(self.phi_first)
        n1, n2 = math.cos(self.phi_last), math.sin(self.phi_last)
        a1, a2, b1, b2 = self.x0, self.y0, self.x1, self.y1
        div = m1 * n1 + m2 * n2
        if div <= 0.5:
            return
        l_ = ((a2 - b2) * m2 + (a1 - b1) * m1) / div
        if not l_ > 0.0:
            return
        k = ((b2 - a2) * n2 + (b1 - a1) * n1) / div
        if not k < 0.0:
            return
        self.closed = True
        self.u_close_min, self.u_close_max = self.u0 + 0.5 * k * div, self.u1 + 0.5 * l_ * div
        div = m1 * n2 - m2 * n1
        if abs(div) > 1.0e-6:                            # dCrgParallelLimit
            l_ = (m1 * (a2 - b2) + m2 * (b1 - a1)) / div
            if l_ >= 0.0:
                k = (n1 * (a2 - b2) + n2 * (b1 - a1)) / div
                if k <= 0.0:
                    self.u_close_min, self.u_close_max = self.u0 + k, self.u1 + l_

    def _heading_at(self, u: float) -> float:
        """The heading [rad] at u as the C API's crgEvaluv2pk reports it (start/end heading near the ends)."""
        frac = (u - self.u0) / self.du
        index = 0 if frac < 0.0 else min(int(frac), self.nu - 2)
        n_half = max(int(0.5 / self.du), 1)
        n_phi = 0 if self.phi is None else self.nu
        if n_half > index:
            return self.phi_first
        if index + n_half >= n_phi:
            return self.phi_last
        return float(self.phi[index])

    def _transform(self) -> None:
        """Move the road by the reference-point or reference-line-offset modifiers (crgDataApplyTransformations)."""
        m = self.modifiers
        to = [m.get("refpoint_x", 0.0), m.get("refpoint_y", 0.0), m.get("refpoint_z", 0.0)]
        angle = m.get("refpoint_phi", 0.0)
        u_pos, v_pos = m.get("refpoint_u", self.u0), m.get("refpoint_v", 0.0)
        if "refpoint_u_fraction" in m:
            u_pos = self.u0 + m["refpoint_u_fraction"] * (self.u1 - self.u0) + m.get("refpoint_u_offset", 0.0)
        if "refpoint_v_fraction" in m:
            v_pos = (self.v_first + m["refpoint_v_fraction"] * (self.v_last - self.v_first)
                     + m.get("refpoint_v_offset", 0.0))
        by_point = any(k in m for k in ("refpoint_x", "refpoint_y", "refpoint_z", "refpoint_phi", "refpoint_u",
                                        "refpoint_u_fraction", "refpoint_v", "refpoint_v_fraction"))
        if by_point:
            fx, fy = (float(c[0]) for c in self.uv_to_xy([u_pos], [v_pos]))
            fz = float(self.eval_uv([u_pos], [v_pos])[0])
            angle -= self._heading_at(u_pos)
            centre = (fx, fy)
        else:
            offsets = ("refline_offset_x", "refline_offset_y", "refline_offset_z", "refline_offset_phi")
            if not any(k in m for k in offsets):
                return
            fx, fy = self.x0, self.y0
            centre = (m.get("refline_rotcenter_x", fx), m.get("refline_rotcenter_y", fy))
            fz = float(self.eval_uv([0.0], [0.0], options=False)[0])
            fz = 0.0 if math.isnan(fz) else fz
            to = [fx + m.get("refline_offset_x", 0.0), fy + m.get("refline_offset_y", 0.0),
                  fz + m.get("refline_offset_z", 0.0)]
            angle = m.get("refline_offset_phi", 0.0)
        self._move(centre, angle, to[0] - fx, to[1] - fy, to[2] - fz)

    def _move(self, centre: tuple[float, float], angle: float, dx: float, dy: float, dz: float) -> None:
        """Rotate the road by ``angle`` [rad] about ``centre`` [m], then shift it by (dx, dy, dz) [m]."""
        self.phi_first += angle
        self.phi_last += angle
        if self.phi is not None:
            self.phi = self.phi + angle
        (self.x0, self.x1), (self.y0, self.y1) = (
            tuple(float(c) for c in a) for a in _rotate([self.x0, self.x1], [self.y0, self.y1], *centre, angle))
        self.x, self.y = _rotate(self.x, self.y, *centre, angle)
        self.x, self.y = self.x + dx, self.y + dy
        self.x0, self.x1, self.y0, self.y1 = self.x0 + dx, self.x1 + dx, self.y0 + dy, self.y1 + dy
        if self.refz is not None:
            self.refz = self.refz + dz
            self.refz_first, self.refz_last = self.refz_first + dz, self.refz_last + dz
        elif self.def_zstart:
            self.refz_first, self.refz_last = self.refz_first + dz, self.refz_last + dz
        else:
            self.z_mean += dz

    # ---- evaluation --------------------------------------------------------------------------------------
    def _wrap_closed(self, u: np.ndarray) -> np.ndarray:
        """u on a closed track brought into [u_close_min, u_close_max] (REFLINE_CONTINUATION = 1 only)."""
        if not (self.closed and self.options.get("refline_continuation", 0) == 1):
            return u
        lo, hi = self.u_close_min, self.u_close_max
        out = (u < lo) | (u > hi)
        w = np.fmod(u - lo, hi - lo)
        return np.where(out, np.where(w > 0.0, w + lo, w + hi), u)

    def uv_to_xy(self, u, v) -> tuple[np.ndarray, np.ndarray]:
        """World (x, y) [m] of road points (u, v) [m] (arrays of one shape), as crgEvaluv2xy."""
        u = self._wrap_closed(np.asarray(u, dtype=float))
        v = np.asarray(v, dtype=float)
        n, X, Y = self.nu, self.x, self.y
        frac = (u - self.u0) / self.du
        index = np.where(frac < 0.0, 0, np.minimum(np.floor(np.maximum(frac, 0.0)), n - 2)).astype(np.intp)
        frac = frac - index
        p1x, p1y, p2x, p2y = X[index], Y[index], X[index + 1], Y[index + 1]

        def unit(ax, ay):
            length = np.sqrt(ax * ax + ay * ay)
            ok = length >= 1.0e-10
            return np.where(ok, ax / np.where(ok, length, 1.0), ax), np.where(ok, ay / np.where(ok, length, 1.0), ay)
        n12 = unit(-(p2y - p1y), p2x - p1x)
        prev = np.maximum(index - 1, 0)
        n1 = unit(-(p2y - Y[prev]), p2x - X[prev])
        n1 = tuple(np.where(index > 0, a, b) for a, b in zip(n1, n12))
        nxt = np.minimum(index + 2, n - 1)
        n2 = unit(-(Y[nxt] - p1y), X[nxt] - p1x)
        n2 = tuple(np.where(index < n - 2, a, b) for a, b in zip(n2, n12))
        out = []
        for nn, (px, py) in ((n1, (p1x, p1y)), (n2, (p2x, p2y))):
            dot = nn[0] * n12[0] + nn[1] * n12[1]
            big = np.abs(dot) > 1.0e-10
            scale = np.where(big, dot, 1.0)
            out.append((px + v * nn[0] / scale, py + v * nn[1] / scale))
        (ax, ay), (bx, by) = out
        x, y = ax + frac * (bx - ax), ay + frac * (by - ay)
        cf, sf, cl, sl = (math.cos(self.phi_first), math.sin(self.phi_first), math.cos(self.phi_last),
                          math.sin(self.phi_last))
        d0, d1 = frac * self.du, (frac - 1.0) * self.du
        x = np.where(frac < 0, self.x0 + d0 * cf - v * sf, np.where(frac > 1, self.x1 + d1 * cl - v * sl, x))
        y = np.where(frac < 0, self.y0 + d0 * sf + v * cf, np.where(frac > 1, self.y1 + d1 * sl + v * cl, y))
        return x, y

    def _coarse_nearest(self, px: np.ndarray, py: np.ndarray) -> np.ndarray:
        """Index of the nearest of every tenth reference-line point and the last (first one on ties)."""
        n, i, idx = self.nu, 0, []
        while True:
            idx.append(i)
            if i < n - 10:
                i += 10
            elif i < n - 1:
                i = n - 1
            else:
                break
        idx = np.asarray(idx)
        best = np.zeros(px.shape, dtype=np.intp)
        best_d = np.full(px.shape, np.inf)
        for i in idx:                                    # strict '<': the first of equal distances wins
            d = (px - self.x[i]) ** 2 + (py - self.y[i]) ** 2
            closer = d < best_d
            best, best_d = np.where(closer, i, best), np.where(closer, d, best_d)
        return best

    def _walk(self, px, py, k):
        """Walk each start index k (>= 1) up while the point is ahead of the normal at k, then down while it
        is behind the normal at k - 1 (crgEvalxy2uv); on a closed track the walk may wrap once."""
        n, X, Y = self.nu, self.x, self.y
        t_dprod = np.zeros(px.shape)
        active = np.ones(px.shape, dtype=bool)
        for _ in range(2 * n + 2):
            kp1 = np.minimum(k + 1, n - 1)
            dprod = (px - X[k]) * (X[kp1] - X[k - 1]) + (py - Y[k]) * (Y[kp1] - Y[k - 1])
            ahead = active & (dprod > 0.0)
            up = ahead & (k < n - 1)
            wrap = ahead & ~up & self.closed
            if self.closed:
                t = (px - X[0]) * (X[1] - X[0]) + (py - Y[0]) * (Y[1] - Y[0])
                t_dprod = np.where(wrap, t, t_dprod)
                wrap &= t > 0.0
            k = np.where(up, k + 1, np.where(wrap, 1, k))
            active = up | wrap
            if not active.any():
                break
        active = np.ones(px.shape, dtype=bool)
        for _ in range(2 * n + 2):
            km2 = np.maximum(k - 2, 0)
            dprod = (px - X[k - 1]) * (X[k] - X[km2]) + (py - Y[k - 1]) * (Y[k] - Y[km2])
            behind = active & (dprod < 0.0)
            down = behind & (k > 1)
            wrap = behind & ~down & self.closed & (t_dprod == 0.0)
            if self.closed:
                last = n - 1
                t = (px - X[last]) * (X[last] - X[last - 1]) + (py - Y[last]) * (Y[last] - Y[last - 1])
                t_dprod = np.where(wrap, t, t_dprod)
                wrap &= t < 0.0
            k = np.where(down, k - 1, np.where(wrap, n - 1, k))
            active = down | wrap
            if not active.any():
                break
        return k

    def xy_to_uv(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """Road (u, v) [m] of world points (x, y) [m] (arrays of one shape), as crgEvalxy2uv without history."""
        px, py = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        n, X, Y = self.nu, self.x, self.y
        k = self._walk(px, py, np.maximum(self._coarse_nearest(px, py), 1))
        km2 = np.maximum(k - 2, 0)
        x0, x1, x2, y0, y1, y2 = X[km2], X[k - 1], X[k], Y[km2], Y[k - 1], Y[k]
        x2x1, y2y1 = x2 - x1, y2 - y1
        xxx1, yyy1 = px - x1, py - y1
        v = (x2x1 * yyy1 - y2y1 * xxx1) / np.sqrt(x2x1 * x2x1 + y2y1 * y2y1)
        kp1 = np.minimum(k + 1, n - 1)
        x3x1, y3y1 = X[kp1] - x1, Y[kp1] - y1
        dprod = xxx1 * (x2 - x0) + yyy1 * (y2 - y0)
        ta = dprod / ((x2 - x0) * x2x1 + (y2 - y0) * y2y1)
        tb = (x3x1 * (x2 - px) + y3y1 * (y2 - py)) / (x3x1 * x2x1 + y3y1 * y2y1)
        u = (k - 1) * self.du + ta / (ta + tb) * self.du + self.u0
        cf, sf, cl, sl = (math.cos(self.phi_first), math.sin(self.phi_first), math.cos(self.phi_last),
                          math.sin(self.phi_last))
        # the C API tests its option id 1 (BORDER_MODE_U) for the value 1 here, where it means
        # REFLINE_CONTINUATION = 1 (close track); mirrored as it is
        closing = self.closed and self.options.get("border_mode_u") == 1
        lo, hi = (self.u_close_min, self.u_close_max) if closing else (self.u0, self.u1)
        before, after = u < lo, u > hi
        d0x, d0y, d1x, d1y = px - self.x0, py - self.y0, px - self.x1, py - self.y1
        u_start, v_start = self.u0 + d0x * cf + d0y * sf, d0y * cf - d0x * sf
        u_end, v_end = self.u1 + d1x * cl + d1y * sl, d1y * cl - d1x * sl
        if closing:                                       # past the closed end: measured from the start
            before, after = after, before
        u_new = np.where(before, u_start, np.where(after, u_end, u))
        v = np.where(before, v_start, np.where(after, v_end, v))
        return u_new, v

    def _border_u(self, u, opts):
        """The u part of crgDataEvaluv2z: (iu, frac, u, in_core, calc_value, calc_bank, smooth_base, z_offset,
        valid) per point, for the border mode BORDER_MODE_U beyond [u0, u1]."""
        frac = (u - self.u0) / self.du
        out = (u < self.u0) | (u > self.u1)
        mode = opts.get("border_mode_u", BORDER_KEEP) if opts is not None else None
        valid = ~out if mode in (None, BORDER_NONE) else np.ones(u.shape, dtype=bool)
        in_core, calc_value = ~out, np.ones(u.shape, dtype=bool)
        calc_bank, no_index = np.ones(u.shape, dtype=bool), np.zeros(u.shape, dtype=bool)
        smooth_base = np.where(out, np.where(frac < 0.0, 1, 2), 0)
        if mode == BORDER_KEEP:
            no_index = out & (frac < 0.0)
            frac = np.where(no_index, 0.0, frac)
        elif mode == BORDER_ZERO:
            calc_value, calc_bank = ~out, ~out
        elif mode in (BORDER_REPEAT, BORDER_REFLECT):
            smooth_base = np.zeros(u.shape, dtype=int)
            frac, u = self._fold(u, frac, out, self.u0, self.u1, self.du, mode)
            in_core = np.ones(u.shape, dtype=bool)
        z_offset = np.where(out, opts.get("border_offset_u", 0.0) if opts is not None else 0.0, 0.0)
        frac = np.maximum(frac, 0.0)
        index = np.floor(frac).astype(np.intp)
        top = index >= self.nu - 1
        index = np.where(no_index, 0, np.where(top, self.nu - 2, index))
        frac = np.where(no_index, 0.0, np.where(top, 1.0, frac - index))
        return index, frac, u, in_core, calc_value, calc_bank, smooth_base, z_offset, valid, mode

    @staticmethod
    def _fold(a, frac, out, first, last, inc, mode):
        """Repeat / reflect an equidistant axis: (frac, a) brought back into [first, last] where ``out``."""
        size = last - first
        max_frac = size / inc
        if mode == BORDER_REPEAT:
            f = np.fmod((a - first) / inc, max_frac)
            f = np.where(f < 0.0, f + max_frac, f)
        else:
            rep = np.trunc((a - first) / size)
            f = np.abs(frac) - np.abs(rep) * max_frac
            f = np.where(np.fmod(np.abs(rep), 2) == 1, max_frac - f, f)
        frac = np.where(out, f, frac)
        return frac, np.where(out, first + frac * inc, a)

    def _border_v_equidistant(self, v, opts):
        """The v part for long sections numbered 1..N (equidistant v): (iv, frac, v, in_core, calc_value,
        z_offset, valid, mode)."""
        first, last, inc = self.v_first, self.v_last, self.v_inc
        frac = (v - first) / inc
        out = (v < first) | (v > last)
        mode = opts.get("border_mode_v", BORDER_KEEP) if opts is not None else None
        valid = ~out if mode in (None, BORDER_NONE) else np.ones(v.shape, dtype=bool)
        in_core, calc_value = ~out, np.ones(v.shape, dtype=bool)
        no_index = np.zeros(v.shape, dtype=bool)
        if mode == BORDER_KEEP:
            no_index = out & (frac < 0.0)
        elif mode == BORDER_ZERO:
            calc_value = ~out
        elif mode in (BORDER_REPEAT, BORDER_REFLECT):
            frac, v = self._fold(v, frac, out, first, last, inc, mode)
            in_core = np.ones(v.shape, dtype=bool)
        z_offset = np.where(out, opts.get("border_offset_v", 0.0) if opts is not None else 0.0, 0.0)
        frac = np.maximum(frac, 0.0)
        index = np.floor(frac).astype(np.intp)
        top = index >= len(self.v) - 1
        index = np.where(no_index, 0, np.where(top, len(self.v) - 2, index))
        frac = np.where(no_index, 0.0, np.where(top, 1.0, frac - index))
        return index, frac, v, in_core, calc_value, z_offset, valid, np.where(out, mode if mode else 0, BORDER_KEEP)

    def _border_v_positions(self, v, opts):
        """The v part for long sections at explicit positions (searched on the v grid)."""
        first, last, grid = self.v_first, self.v_last, self.v
        out = (v < first) | (v > last)
        pos = v.copy()
        near_first, near_last = np.abs(pos - first) < _MAX_BORDER_ERROR, np.abs(pos - last) < _MAX_BORDER_ERROR
        near = out & (near_first | near_last)
        pos = np.where(out & near_first, first, np.where(out & near_last & ~near_first, last, pos))
        mode_opt = opts.get("border_mode_v", BORDER_KEEP) if opts is not None else None
        far = out & ~near
        valid = ~far if mode_opt in (None, BORDER_NONE) else np.ones(v.shape, dtype=bool)
        mode = np.where(far, mode_opt if mode_opt is not None else 0, BORDER_KEEP)
        calc_value = ~(far & (mode == BORDER_ZERO))
        in_core = ~out
        span = last - first
        rep = far & (mode == BORDER_REPEAT)
        hi, lo = pos > last, pos < first
        wrapped = np.where(hi, first + np.fmod(pos - last, span), np.where(lo, last + np.fmod(pos - first, span), pos))
        wrapped = np.where(np.abs(wrapped - first) < _MAX_BORDER_ERROR, first,
                           np.where(np.abs(wrapped - last) < _MAX_BORDER_ERROR, last, wrapped))
        ref = far & (mode == BORDER_REFLECT)
        rem = np.where(hi, np.fmod(pos - last, span), np.fmod(pos - first, span))
        seq = np.abs(np.trunc(np.where(hi, pos - last, pos - first) / span))
        revert = np.where(hi, np.fmod(seq, 2) == 0, np.fmod(seq, 2) == 1)
        reflected = np.where(hi, np.where(revert, last - rem, first + rem),
                             np.where(revert, last + rem, first - rem))
        reflected = np.where(hi | lo, reflected, pos)
        pos = np.where(rep, wrapped, np.where(ref, reflected, pos))
        in_core = in_core | rep | ref
        z_offset = np.where(out, opts.get("border_offset_v", 0.0) if opts is not None else 0.0, 0.0)
        index = np.clip(np.searchsorted(grid, pos, side="right") - 1, 0, len(grid) - 2)
        frac = np.clip((pos - grid[index]) / (grid[index + 1] - grid[index]), 0.0, 1.0)
        return index, frac, v, in_core, calc_value, z_offset, valid, mode

    def eval_uv(self, u, v, options: bool = True) -> np.ndarray:
        """z [m] at road points (u, v) [m] (arrays of one shape) as crgEvaluv2z with the road's options
        (``options=False``: the C API's evaluation without an option list); NaN where the C API returns no
        value (border mode 0 beyond the grid)."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return self._eval_uv(*np.broadcast_arrays(np.atleast_1d(np.asarray(u, dtype=float)),
                                                      np.atleast_1d(np.asarray(v, dtype=float))), options)

    def _eval_uv(self, u, v, options: bool) -> np.ndarray:
        """:meth:`eval_uv` on broadcast arrays."""
        opts = self.options if options else None
        if opts is not None:
            u = self._wrap_closed(u)
        iu, fu, u, core_u, value_u, bank_u, smooth_base, off_u, ok_u, mode_u = self._border_u(u, opts)
        border_v = self._border_v_equidistant if self.v_equidistant else self._border_v_positions
        iv, fv, v, core_v, value_v, off_v, ok_v, mode_v = border_v(v, opts)
        z00 = self.z[iv, iu].astype(float)
        z10 = self.z[iv, iu + 1].astype(float) - z00
        z01 = self.z[iv + 1, iu].astype(float)
        z11 = self.z[iv + 1, iu + 1].astype(float) - (z10 + z01)
        z01 = z01 - z00
        bilinear = (z11 * fv + z10) * fu + z01 * fv + z00 + self.z_mean
        z = np.where(value_u & value_v, bilinear, 0.0)
        base, scale = self._smooth_base_and_scale(u, core_u, smooth_base, opts)
        fu = np.clip(fu, 0.0, 1.0)
        if self.refz is not None:
            z = z + self.refz[iu] + fu * (self.refz[iu + 1] - self.refz[iu])
        else:
            z = z + self.refz_first
        if self.has_bank:
            bank = self.bank[iu] + fu * (self.bank[iu + 1] - self.bank[iu]) if self.bank is not None \
                else np.full(u.shape, self.bank_first)
            z = z + np.where(bank_u, bank * np.clip(v, self.v_first, self.v_last), 0.0)
        offset = off_u + off_v
        out_u, out_v = ~core_u, core_u & ~core_v
        z = np.where(out_u & (mode_u == BORDER_ZERO), offset, np.where(out_u & (mode_u == BORDER_KEEP), z + offset, z))
        z = np.where(out_v & (mode_v == BORDER_ZERO), offset, np.where(out_v & (mode_v == BORDER_KEEP), z + offset, z))
        z = np.where(scale < 1.0, base + (z - base) * scale, z)
        return np.where(ok_u & ok_v, z, np.nan)

    def _smooth_base_and_scale(self, u, core_u, smooth_base, opts):
        """(base [m], scale [1]) of the BORDER_SMOOTH_UBEG/UEND blend at the ends of the road."""
        base, scale = np.zeros(u.shape), np.ones(u.shape)
        if opts is None or not ({"border_smooth_ubeg", "border_smooth_uend"} & set(opts)):
            return base, scale
        code = smooth_base.copy()
        eligible = core_u | (smooth_base > 0)
        if "border_smooth_ubeg" in opts:
            zone = opts["border_smooth_ubeg"]
            hit = eligible & (u - self.u0 <= zone)
            scale = np.where(hit, np.where(u < self.u0, 0.0, (u - self.u0) / zone), scale)
            code = np.where(hit, 1, code)
        if "border_smooth_uend" in opts:
            zone = opts["border_smooth_uend"]
            hit = eligible & (self.u1 - u <= zone)
            scale = np.where(hit, np.where(u > self.u1, 0.0, (self.u1 - u) / zone), scale)
            code = np.where(hit, 2, code)
        first = self.refz[0] if self.refz is not None else self.refz_first
        last = self.refz[-1] if self.refz is not None else self.refz_last
        base = np.where(code == 1, first, np.where(code == 2, last, 0.0))
        smoothed = eligible & (scale < 1.0)
        return base, np.where(smoothed, scale, 1.0)

    def eval_xy(self, x, y) -> np.ndarray:
        """z [m] at world points (x, y) [m] as crgEvalxy2z: (u, v) of the point, then :meth:`eval_uv`."""
        u, v = self.xy_to_uv(np.atleast_1d(np.asarray(x, float)), np.atleast_1d(np.asarray(y, float)))
        return self.eval_uv(u, v)


def resolve_crg_path(path: str | Path) -> Path:
    """The file of an OpenCRG road: as given (relative to the working directory, as the grid road's CSV), else
    a sample of the package (``tire_fmu/roads/data``) by that name."""
    p = Path(path).expanduser()
    if p.is_file() or p.is_absolute():
        return p
    packaged = DATA_DIR / p
    return packaged if packaged.is_file() else p


def read_crg(path: str | Path) -> CrgRoad:
    """Read an OpenCRG file (ASCII or binary data, includes, options, modifiers) into a :class:`CrgRoad`.

    Raises:
        CrgError: the file is missing or malformed (the message names the file, the line and what).
    """
    p = resolve_crg_path(path)
    hdr = _Header()
    _read_header(p, hdr, 0)
    if hdr.data is None:
        raise CrgError(f"{p}: no data section (a '$$$$' line followed by the data) in the file or its includes")
    return CrgRoad(hdr, _records(hdr))


def is_straight_along_x(road: CrgRoad) -> bool:
    """True if the road's reference line is straight along +x (then world (x, y) = (x_ref(u), y0 + v))."""
    heading = np.array([road.phi_first, road.phi_last] + ([] if road.phi is None else list(road.phi)))
    return bool(np.all(np.abs(np.sin(heading)) < 1e-12) and np.all(np.cos(heading) > 0.0)
                and np.all(np.abs(road.y - road.y0) < 1e-12))


@functools.lru_cache(maxsize=4)
def _world_grid(path: str, mtime_ns: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(xs, ys, Z) [m] of the world road of an OpenCRG file (see :func:`crg_grid_profile`); remembered per file
    version (every instance and reset of the FMU asks again)."""
    road = read_crg(path)
    if is_straight_along_x(road):
        xs = road.x.copy()
        ys = road.y0 + road.v
        U, V = np.meshgrid(road.u0 + road.du * np.arange(road.nu), road.v, indexing="ij")
        return xs, ys, road.eval_uv(U, V)
    # curved or turned: sample z(x, y) on a world grid of the road's own increments over its area and MARGIN
    dv = float(np.min(np.diff(road.v)))
    U, V = np.meshgrid(road.u0 + road.du * np.arange(road.nu), road.v[[0, -1]], indexing="ij")
    X, Y = road.uv_to_xy(U, V)
    margin = MARGIN
    xs = np.arange(X.min() - margin, X.max() + margin + road.du, road.du)
    ys = np.arange(Y.min() - margin, Y.max() + margin + dv, dv)
    if len(xs) * len(ys) > 20_000_000:
        raise CrgError(f"{path}: the curved road's world grid would have {len(xs)} x {len(ys)} points "
                       "(over 2e7); the world road needs a straight reference line for a road this large")
    Xg, Yg = np.meshgrid(xs, ys, indexing="ij")
    Z = np.empty(Xg.shape)
    for i in range(0, len(xs), 200):                      # in blocks: the search holds a few arrays per point
        Z[i:i + 200] = road.eval_xy(Xg[i:i + 200], Yg[i:i + 200]).reshape(Xg[i:i + 200].shape)
    return xs, ys, Z


def crg_grid_profile(path: str | Path) -> GridProfile:
    """The OpenCRG road at ``path`` as a world road (a :class:`~.profiles.GridProfile` z(x, y), bilinear).

    A reference line straight along +x (after the file's modifiers, by default the C API's move of the start of
    the right border to the origin, heading 0) gives the CRG grid itself: exact at every point, the C API's
    bilinear cells.  A curved (or turned) road is sampled exactly (:meth:`CrgRoad.eval_xy`) at the nodes of a
    world grid of its own increments (du along x, the smallest dv along y) over its area and MARGIN = 2.5 m around, and
    interpolated bilinearly between (an interpolation of the same order as the CRG grid's own).  Beyond the grid
    the world road holds its border value (the C API's default border mode 2 without offset); a NaN (border mode
    0) is an error.
    """
    p = resolve_crg_path(path)
    if not p.is_file():
        raise CrgError(f"OpenCRG file {str(path)!r} does not exist (relative paths: from the working directory, "
                       f"or a sample in {DATA_DIR})")
    xs, ys, Z = _world_grid(str(p.resolve()), p.stat().st_mtime_ns)
    if np.isnan(Z).any():
        raise CrgError(f"{p}: the road has no value (NaN) at some points of its world grid: missing grid values "
                       "kept (a $ROAD_CRG_MODS block without GRID_NAN_MODE 1 or 2) or BORDER_MODE 0")
    profile = GridProfile(xs, ys, Z, label=str(p))
    profile.crg_path = str(p)
    return profile


def _from_spec(spec: dict) -> GridProfile:
    """The road type ``crg`` of :func:`~.profiles.profile_from_spec` (``{"type": "crg", "path": ...}``)."""
    if set(spec) != {"path"}:
        raise RoadError(f"road type 'crg' takes exactly 'path' (and 'cross_slope'), got {sorted(spec)}")
    return crg_grid_profile(spec["path"])


ROAD_TYPES["crg"] = _from_spec
