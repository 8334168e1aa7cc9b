"""``import pybullet`` without its "pybullet build time" banner, which its C code prints at
import (stdout carries results here). Every module of arm6r_gym takes pybullet from here."""

from __future__ import annotations

import contextlib
import os
import sys

__all__ = ["BulletClient", "pybullet"]


def _import_quietly():
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    import ctypes

    sys.stdout.flush()
    sys.stderr.flush()
    saved = {fd: os.dup(fd) for fd in (1, 2)}
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        for fd in saved:
            os.dup2(devnull, fd)
        import pybullet

        with contextlib.suppress(Exception):
            ctypes.CDLL(None).fflush(None)             # the banner may sit in C's stdio buffers
    finally:
        for fd, copy in saved.items():
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)
    return pybullet


pybullet = _import_quietly()
from pybullet_utils.bullet_client import BulletClient  # noqa: E402  (after the quiet import)
