"""The SPOT bench process planner protocol, version 1 (docs/process-protocol.md), for Python planners.

Standard library only. A planner is an object with two methods:

    hello(msg) -> dict     # msg: the `hello` request; return {"name": ..., "wants_cloud": bool}
    plan(msg) -> dict      # msg: a `plan` request; return a `plan` reply (see the helpers below)

and `serve(planner)` runs the protocol on stdin/stdout until `bye`. Diagnostics go to stderr
(the loop keeps them in a per-trial log); never print anything else to stdout.
"""
import base64
import json
import math
import struct
import sys

PROTOCOL_VERSION = 1
MODES = ("idle", "initial", "incremental", "backup", "hover", "goal_reached")


def decode_vectors(text, n):
    """A cloud field (`f32le-base64`, n x 3 float32) as a list of (x, y, z) tuples."""
    raw = base64.b64decode(text)
    if len(raw) != 12 * n:
        raise ValueError("cloud field holds %d bytes, expected %d" % (len(raw), 12 * n))
    values = struct.unpack("<%df" % (3 * n), raw)
    return [values[i:i + 3] for i in range(0, 3 * n, 3)]


def keep(modes=(), message=""):
    """Reply: keep flying the active trajectory."""
    return {"type": "plan", "status": "keep", "modes": list(modes), "message": message}


def no_path(modes=(), message=""):
    """Reply: nothing found this cycle (the active trajectory, which ends at rest, stays)."""
    return {"type": "plan", "status": "no_path", "modes": list(modes), "message": message}


def waypoints(points, modes=(), message=""):
    """Reply: a new trajectory through [(t, (x, y, z), (vx, vy, vz)), ...]; the first must be the
    request's start (t and p). The loop joins them with quintic pieces (C2)."""
    wps = [{"t": t, "p": list(p), "v": list(v)} for t, p, v in points]
    return {"type": "plan", "status": "new_trajectory", "modes": list(modes), "message": message,
            "waypoints": wps}


def polynomial(breaks, coeffs, modes=(), message=""):
    """Reply: a new piecewise polynomial (breaks: N + 1 times; coeffs: N lists of 3 x (deg + 1)
    numbers, x row then y row then z row, lowest power first, in t - breaks[i])."""
    return {"type": "plan", "status": "new_trajectory", "modes": list(modes), "message": message,
            "trajectory": {"breaks": list(breaks), "coeffs": [list(c) for c in coeffs]}}


def _check_finite(obj):
    if isinstance(obj, float) and not math.isfinite(obj):
        raise ValueError("a reply holds a non-finite number")
    if isinstance(obj, dict):
        for v in obj.values():
            _check_finite(v)
    elif isinstance(obj, (list, tuple)):
        for v in obj:
            _check_finite(v)


def _send(obj):
    _check_finite(obj)
    sys.stdout.write(json.dumps(obj, separators=(",", ":"), allow_nan=False) + "\n")
    sys.stdout.flush()


def serve(planner, stdin=None):
    """Answer requests until `bye` or the end of input."""
    stdin = stdin or sys.stdin
    for line in stdin:
        msg = json.loads(line)
        kind = msg.get("type")
        if kind == "hello":
            reply = dict(planner.hello(msg))
            reply.setdefault("wants_cloud", False)
            reply.update({"type": "hello", "protocol": PROTOCOL_VERSION})
            _send(reply)
        elif kind == "plan":
            reply = dict(planner.plan(msg))
            reply["type"] = "plan"
            _send(reply)
        elif kind == "bye":
            return
        else:
            raise ValueError("unknown message type %r" % kind)
