"""libfringe from Python: single-frame 3D scanning from De Bruijn colour-coded fringes.

    import fringe
    cal = fringe.Calibration.load("calib.fcal")  # or a calib.yaml
    r = cal.decode(frame)            # (H, W, 3) uint8 RGB; bgr=True for OpenCV frames
    r.height, r.points, r.mask, r.phase, r.quality, r.colour   # numpy views, no copies

fringe.Pattern makes the projected pattern, fringe.wrapped_phase the grey-mode
wrapped phase. Failures raise fringe.Error; its exit_code is the one the
fringe command would exit with.
"""
from ._fringe import (  # noqa: F401
    FLAG_DARK,
    FLAG_EDGE,
    FLAG_NO_ORDER,
    FLAG_RANGE,
    FLAG_SATURATED,
    FLAG_VALID,
    Calibration,
    Error,
    GreyResult,
    Pattern,
    Result,
    __version__,
    wrapped_phase,
)

__all__ = ["Calibration", "Error", "GreyResult", "Pattern", "Result", "wrapped_phase", "__version__"]
