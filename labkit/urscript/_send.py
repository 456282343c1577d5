"""Sending in :mod:`labkit.urscript`: URScript text to a controller's script port."""

from __future__ import annotations

import socket

import numpy as np

from ._builders import script_from_program
from ._program import Program, _number

#: Secondary client interface, accepts URScript (Universal Robots' documentation of the client
#: interfaces; Universal_Robots_Client_Library ``primary/package_header.h``, UR_SECONDARY_PORT =
#: 30002).
PORT_SECONDARY = 30002


def send(program, host: str, port: int = PORT_SECONDARY, *, timeout: float = 5.0) -> int:
    """Write a program to a UR controller's script port over a plain TCP socket.

    Nothing is validated here: build the text with :func:`validated_script`. There is no
    default host, on purpose.

    Parameters
    ----------
    program : Program or str
        A program (formatted with :func:`script_from_program`) or URScript text (ASCII).
    host : str
        Controller address, e.g. ``"192.168.56.101"`` (URSim).
    port : int
        30002 (secondary client, the default), 30001 (primary) or 30003 (real-time) accept
        URScript (Universal Robots' documentation of the client interfaces).
    timeout : float
        Seconds for connecting and sending.

    Returns
    -------
    n_bytes : int
        Bytes written.

    Raises
    ------
    OSError
        When the controller cannot be reached (refused, timed out).
    """
    if isinstance(program, Program):
        text = script_from_program(program)
    elif isinstance(program, str):
        text = program if program.endswith("\n") else program + "\n"
    else:
        raise TypeError(f"program: expected a Program or str, got {type(program).__name__}")
    if not isinstance(host, str) or not host.strip():
        raise ValueError(f"host: expected a host name or address, got {host!r}")
    if isinstance(port, bool) or not isinstance(port, int | np.integer) or not 0 < port < 65536:
        raise ValueError(f"port: expected an integer in 1..65535, got {port!r}")
    timeout = _number(timeout, "timeout", minimum=0.0, strict=True)
    try:
        data = text.encode("ascii")
    except UnicodeEncodeError as exc:
        raise ValueError(
            f"program: expected ASCII URScript, got {text[exc.start]!r} at character {exc.start}"
        ) from None
    with socket.create_connection((host, int(port)), timeout=timeout) as sock:
        sock.sendall(data)
    return len(data)
