"""The shipped data (data/ and data/real/) and load_recording, which reads any session."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from ._accuracy import load_accuracy
from ._recording import Recording, _load_calibration_recording
from ._sidecar import _PROCEDURES, read_sidecar, sidecar_path


def _data_dir() -> Path:
    # A wheel installs data/ as the package data labkit/data (pyproject.toml maps it); a checkout
    # (and the editable install of one) keeps it at the top of the repository, beside labkit/.
    package = Path(__file__).resolve().parents[1]  # labkit/ (this file is labkit/io/_sessions.py)
    installed = package / "data"
    return installed if installed.is_dir() else package.parent / "data"


#: The shipped data: the recorded (simulated) sessions the workbooks use (see
#: :func:`list_sessions` and :func:`load_session`) and the real datasets in ``real/``. It is
#: ``data/`` of a checkout, or the package data ``labkit/data`` of an installed wheel.
DATA_DIR = _data_dir()

#: The real measured datasets shipped with labkit, one folder each with its licence and a
#: ``PROVENANCE.md`` (``data/real/README.md`` lists them); see :func:`real_data_path`.
REAL_DATA_DIR = DATA_DIR / "real"


def _session_files(directory) -> list[Path]:
    directory = Path(directory)
    if not directory.is_dir():
        raise ValueError(
            f"directory: expected a folder of recordings, got {str(directory)!r} (not found)"
        )
    return sorted(p for p in directory.glob("*.csv") if sidecar_path(p).is_file())


def list_sessions(procedure: str | None = None, *, directory=DATA_DIR) -> pd.DataFrame:
    """The recorded sessions shipped in ``data/`` (or another folder), one row per recording.

    Parameters
    ----------
    procedure : str, optional
        Only the sessions of this sidecar ``procedure`` (``"tcp"``, ``"plane"``, ``"payload"``,
        or another one the schema knows).
    directory : str or Path, optional
        Folder to list (default :data:`DATA_DIR`); every CSV with a sidecar counts.

    Returns
    -------
    DataFrame
        ``name`` (what :func:`load_session` takes), ``procedure``, ``format``, ``simulated``,
        ``description`` (the sidecar's, or ""), ``path``; sorted by name.

    Raises
    ------
    ValueError
        Unknown ``procedure``; ``directory`` missing.
    RecordingError
        A sidecar that does not match the schema.

    Examples
    --------
    >>> list_sessions("tcp")["name"].tolist()
    ['tcp_good', 'tcp_good_rtde', 'tcp_poor']
    """
    if procedure is not None and procedure not in _PROCEDURES:
        raise ValueError(
            f"procedure: expected one of {', '.join(_PROCEDURES)} or None, got {procedure!r}"
        )
    rows = []
    for path in _session_files(directory):
        meta = read_sidecar(path)
        if procedure is None or meta["procedure"] == procedure:
            rows.append(
                {
                    "name": path.stem,
                    "procedure": meta["procedure"],
                    "format": meta["format"],
                    "simulated": bool(meta["simulated"]),
                    "description": str(meta.get("description", "")),
                    "path": path,
                }
            )
    cols = ["name", "procedure", "format", "simulated", "description", "path"]
    return pd.DataFrame(rows, columns=cols)


def session_path(name: str, *, directory=DATA_DIR) -> Path:
    """Path of a shipped session by name (``"tcp_good"`` or ``"tcp_good.csv"``).

    Parameters
    ----------
    name : str
        A name from :func:`list_sessions`.
    directory : str or Path, optional
        Default :data:`DATA_DIR`.

    Returns
    -------
    Path
        The CSV (its sidecar is beside it).

    Raises
    ------
    TypeError
        ``name`` is not a string.
    ValueError
        No such session (the message lists the names there are).

    Examples
    --------
    >>> session_path("tcp_good").name
    'tcp_good.csv'
    """
    if not isinstance(name, str):
        raise TypeError(f"name: expected a session name (str), got {type(name).__name__}")
    stem = name[:-4] if name.endswith(".csv") else name
    names = [p.stem for p in _session_files(directory)]
    if stem not in names or Path(stem).name != stem:
        raise ValueError(f"name: expected one of {', '.join(names)}, got {name!r}")
    return Path(directory) / f"{stem}.csv"


def load_session(name: str, *, directory=DATA_DIR) -> Recording:
    """Load a shipped session by name: :func:`load_recording` of :func:`session_path`.

    Examples
    --------
    >>> rec = load_session("tcp_poor")
    >>> rec.procedure, len(rec.poses), rec.ground_truth["tcp_m"]
    ('tcp', 4, [-0.00152, 0.14978, 0.11279])
    """
    return load_recording(session_path(name, directory=directory))


def real_data_path(*parts: str) -> Path:
    """A folder or file of the real datasets shipped in ``data/real/`` (:data:`REAL_DATA_DIR`).

    The folders (``data/real/README.md`` describes them; each has a ``PROVENANCE.md``):
    ``ur5e_weijieyong`` (18 teach-pendant readings of a real UR5e and its ``calibration.conf``),
    ``ft_sensor_leledeyuan00`` (seven static force/torque poses and the author's fit) and
    ``factory_calibrations`` (ur_calibration YAML files of real arms, one of them broken).

    Parameters
    ----------
    *parts : str
        Path components below :data:`REAL_DATA_DIR`, e.g. ``("ur5e_weijieyong",
        "calibration.conf")``; none gives the folder itself.

    Returns
    -------
    Path
        The existing folder or file.

    Raises
    ------
    TypeError
        A component that is not a string.
    ValueError
        An empty or absolute component, one that leaves the folder (``..``), or a name that does
        not exist there (the message lists the names that do).

    Examples
    --------
    >>> real_data_path("ur5e_weijieyong", "joint-eef-data.csv").name
    'joint-eef-data.csv'
    >>> sorted(p.name for p in real_data_path().iterdir() if p.is_dir())
    ['factory_calibrations', 'ft_sensor_leledeyuan00', 'ur5e_weijieyong']
    >>> real_data_path("ur5e")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: parts: expected one of README.md, ..., ur5e_weijieyong in real/, got 'ur5e'
    """
    names = []
    for part in parts:
        if not isinstance(part, str):
            raise TypeError(f"parts: expected str components, got {type(part).__name__}")
        if not part.strip() or Path(part).is_absolute() or ".." in Path(part).parts:
            raise ValueError(
                f"parts: expected names relative to the real data folder, got {part!r}"
            )
        names.extend(Path(part).parts)
    # the package's REAL_DATA_DIR, not this module's: assigning labkit.io.REAL_DATA_DIR redirects it
    from . import REAL_DATA_DIR

    path = REAL_DATA_DIR
    for k, name in enumerate(names):
        where = "/".join(("real", *names[:k])) + "/"
        if not path.is_dir():
            raise ValueError(f"parts: {where[:-1]} is a file, not a folder; got {name!r} below it")
        there = sorted(p.name for p in path.iterdir() if not p.name.startswith("."))
        if name not in there:
            raise ValueError(f"parts: expected one of {', '.join(there)} in {where}, got {name!r}")
        path = path / name
    return path


def load_recording(path, *, extra: str = "error") -> Recording:
    """Load a recording and its sidecar, with the checks its procedure needs.

    Accuracy sessions (sidecar ``procedure: "accuracy"``) come back as an
    :class:`AccuracyRecording` (:func:`load_accuracy`); the calibration procedures (``tcp``,
    ``plane``, ``payload``) as :mod:`labkit.io` describes.

    Parameters
    ----------
    path : str or Path
        The CSV; its sidecar is :func:`sidecar_path` of it.
    extra : {"error", "ignore"}, optional
        Passed to the CSV loader.

    Returns
    -------
    Recording

    Raises
    ------
    RecordingError
        Schema problems (file, row, column named); a payload recording without wrench columns; a
        plane recording without exactly one ``origin``, ``x_axis`` and ``y_axis``; an accuracy
        session that :func:`load_accuracy` refuses; a sidecar whose ``csv_sha256`` is not the
        CSV's (naming both files: a new sidecar beside an old CSV, left by an interrupted write).
        The labkit writers always write ``csv_sha256``; a sidecar typed by hand may leave it out,
        and is then loaded without that check.

    Examples
    --------
    >>> rec = load_recording(DATA_DIR / "tcp_good.csv")
    >>> rec.procedure, rec.flange_poses().shape
    ('tcp', (4, 6))
    >>> load_recording(DATA_DIR / "accuracy_repeat.csv").repeats().p_meas.shape
    (5, 30, 3)
    """
    p = Path(path)
    if p.is_file() and sidecar_path(p).is_file() and read_sidecar(p)["procedure"] == "accuracy":
        return load_accuracy(p, extra=extra)
    return _load_calibration_recording(path, extra=extra)
