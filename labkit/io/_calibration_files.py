"""Factory-calibration files: a controller ``calibration.conf`` or an ur_calibration YAML."""

from __future__ import annotations

import os
import types
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ._table import RecordingError

#: Joint entries of an ur_calibration YAML file, base to flange.
CALIBRATION_LINKS = ("shoulder", "upper_arm", "forearm", "wrist_1", "wrist_2", "wrist_3")
#: The delta lists of a controller ``calibration.conf`` [rad, m, m, rad].
CALIBRATION_DELTA_KEYS = ("delta_theta", "delta_a", "delta_d", "delta_alpha")
_XYZ_RPY = ("x", "y", "z", "roll", "pitch", "yaw")


@dataclass(frozen=True, eq=False)
class FactoryCalibrationFile:
    """The numbers of a factory-calibration file, as written (:func:`read_factory_calibration`).

    Attributes
    ----------
    path : Path
        The file.
    form : {"conf", "yaml"}
        A controller ``calibration.conf`` or an ur_calibration YAML file.
    deltas : mapping str -> ndarray, shape (6,)
        ``"conf"``: ``delta_theta, delta_a, delta_d, delta_alpha`` [rad, m, m, rad]
        (:data:`CALIBRATION_DELTA_KEYS`, read-only arrays); empty for ``"yaml"``.
    section, status : str
        ``"conf"``: the section holding the deltas and its ``calibration_status`` (``""`` when
        absent); ``""`` for ``"yaml"``.
    xyz_rpy : ndarray, shape (6, 6), or None
        ``"yaml"``: one row x, y, z [m], roll, pitch, yaw [rad] per joint of
        :data:`CALIBRATION_LINKS` (read-only); ``None`` for ``"conf"``.
    hash : str
        ``"yaml"``: the file's ``hash`` entry (``""`` when absent).
    """

    path: Path
    form: str
    deltas: types.MappingProxyType
    section: str = ""
    status: str = ""
    xyz_rpy: np.ndarray | None = None
    hash: str = ""


#: Most characters of a file's value an error message quotes (:func:`_brief`).
MAX_QUOTED_CHARS = 200
#: Most YAML aliases (``*name``) a factory-calibration file may use: ur_calibration writes none,
#: and a few nested ones already expand to gigabytes ("billion laughs").
MAX_YAML_ALIASES = 8


def _brief(value) -> str:
    """``repr`` of a value read from a file, at most :data:`MAX_QUOTED_CHARS` characters, built
    without expanding it whole (a YAML alias bomb shares one list a billion times)."""
    import reprlib

    r = reprlib.Repr()
    r.maxlevel, r.maxdict, r.maxlist, r.maxtuple, r.maxstring, r.maxother = 3, 8, 8, 8, 60, 60
    text = r.repr(value)
    return text if len(text) <= MAX_QUOTED_CHARS else text[: MAX_QUOTED_CHARS - 3] + "..."


def _finite_numbers(path, vals, what: str, raw) -> np.ndarray:
    arr = np.array(vals, dtype=np.float64)
    if not np.isfinite(arr).all():
        raise RecordingError(path, f"{what}: expected finite numbers, got {_brief(raw)}")
    arr.setflags(write=False)
    return arr


def _read_calibration_conf(path: Path, text: str) -> FactoryCalibrationFile:
    import configparser

    cp = configparser.ConfigParser(
        inline_comment_prefixes=("#", ";"), interpolation=None, strict=False
    )
    try:
        cp.read_string(text, source=str(path))
    except configparser.Error as exc:
        raise RecordingError(path, f"expected an INI-style calibration.conf, got: {exc}") from None
    keys = CALIBRATION_DELTA_KEYS
    for sec in cp.sections():
        if not all(k in cp[sec] for k in keys):
            continue
        deltas = {}
        for k in keys:
            raw = cp[sec][k].strip()
            if not (raw.startswith("[") and raw.endswith("]")):
                raise RecordingError(path, f"{k}: expected a list [v1, ..., v6], got {_brief(raw)}")
            try:
                vals = [float(v) for v in raw[1:-1].split(",") if v.strip()]
            except ValueError:
                raise RecordingError(path, f"{k}: expected numbers, got {_brief(raw)}") from None
            if len(vals) != 6:
                raise RecordingError(path, f"{k}: expected 6 values, got {len(vals)}")
            deltas[k] = _finite_numbers(path, vals, k, raw)
        status = cp[sec].get("calibration_status", "").strip()
        return FactoryCalibrationFile(
            path, "conf", types.MappingProxyType(deltas), section=sec, status=status
        )
    raise RecordingError(
        path,
        f"expected a section with {', '.join(keys)} (the controller's calibration.conf has "
        f"them under [mounting]), found sections {cp.sections()}",
    )


def _read_ur_calibration_yaml(path: Path, text: str) -> FactoryCalibrationFile:
    import yaml  # PyYAML; safe_load builds plain mappings and lists, never objects

    class Loader(yaml.SafeLoader):
        aliases = 0

        def compose_node(self, parent, index):
            if self.check_event(yaml.AliasEvent):
                Loader.aliases += 1
                if Loader.aliases > MAX_YAML_ALIASES:
                    mark = self.peek_event().start_mark
                    raise RecordingError(
                        path,
                        f"line {mark.line + 1}: expected at most {MAX_YAML_ALIASES} YAML aliases "
                        "(*name; ur_calibration writes none), got more: refused, as aliases "
                        "nested a few deep expand to gigabytes",
                    )
            return super().compose_node(parent, index)

    try:
        doc = yaml.load(text, Loader=Loader)  # a SafeLoader that counts aliases
    except yaml.YAMLError as exc:
        raise RecordingError(
            path, f"expected YAML, got a parse error: {_brief(str(exc))}"
        ) from None
    kin = doc.get("kinematics") if isinstance(doc, dict) else None
    if not isinstance(kin, dict):
        raise RecordingError(
            path,
            "expected a top-level 'kinematics' mapping (ur_calibration output), got "
            f"{type(doc).__name__}",
        )
    rows = []
    for link in CALIBRATION_LINKS:
        entry = kin.get(link)
        if not isinstance(entry, dict):
            raise RecordingError(
                path,
                f"kinematics.{link}: expected a mapping with x, y, z, roll, pitch, yaw, got "
                f"{_brief(entry)}",
            )
        try:
            row = [float(entry[k]) for k in _XYZ_RPY]
        except (KeyError, TypeError, ValueError):
            raise RecordingError(
                path,
                f"kinematics.{link}: expected numbers x, y, z, roll, pitch, yaw, got "
                f"{_brief(entry)}",
            ) from None
        rows.append(_finite_numbers(path, row, f"kinematics.{link}", entry))
    return FactoryCalibrationFile(
        path,
        "yaml",
        types.MappingProxyType({}),
        xyz_rpy=_finite_numbers(path, rows, "kinematics", kin),
        hash=(h if isinstance(h := kin.get("hash", ""), str) else _brief(h))[:MAX_QUOTED_CHARS],
    )


def read_factory_calibration(path) -> FactoryCalibrationFile:
    """Read a UR arm's factory-calibration file: a controller ``calibration.conf`` or YAML.

    The form is recognised from the content: ``delta_theta`` makes it a ``calibration.conf``
    (INI, the four :data:`CALIBRATION_DELTA_KEYS` lists of six numbers in one section, usually
    ``[mounting]``), ``kinematics`` an ur_calibration YAML file (read with PyYAML's
    ``safe_load``; x, y, z, roll, pitch, yaw for each of :data:`CALIBRATION_LINKS`). The
    numbers come back as written; :func:`labkit.factory_calibration.load_calibration` turns
    them into a calibrated model. The file is only read.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    FactoryCalibrationFile

    Raises
    ------
    RecordingError
        Naming the file: missing, not text, of neither form, or a malformed entry (named, e.g.
        ``delta_theta: expected 6 values, got 3`` or ``kinematics.shoulder: expected numbers``).

    Examples
    --------
    >>> from labkit.io import real_data_path
    >>> c = read_factory_calibration(real_data_path("ur5e_weijieyong", "calibration.conf"))
    >>> c.form, c.section, c.deltas["delta_a"].shape
    ('conf', 'mounting', (6,))
    """
    if not isinstance(path, str | os.PathLike):
        raise TypeError(f"path: expected a str or os.PathLike, got {type(path).__name__}")
    p = Path(path)
    if not p.is_file():
        raise RecordingError(p, "file not found")
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise RecordingError(p, "expected a text file, got undecodable bytes") from None
    if "delta_theta" in text:
        return _read_calibration_conf(p, text)
    if "kinematics" in text:
        return _read_ur_calibration_yaml(p, text)
    raise RecordingError(
        p,
        "expected a calibration.conf (delta_theta, ...) or an ur_calibration YAML "
        "(kinematics: ...), got neither",
    )
