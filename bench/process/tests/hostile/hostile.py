#!/usr/bin/env python3
"""A planner that misbehaves in one named way (argv[1]), for the process planner's tests."""
import json
import os
import sys
import time

mode = sys.argv[1]


def send(text):
    sys.stdout.write(text + "\n")
    sys.stdout.flush()


def hello(protocol=1):
    send(json.dumps({"type": "hello", "protocol": protocol, "name": "hostile-" + mode}))


if mode == "exit_at_once":
    sys.exit(3)
for line in sys.stdin:
    msg = json.loads(line)
    if msg["type"] == "hello":
        if mode == "wrong_version":
            hello(2)
        elif mode == "fork_child":
            pid = os.fork()
            if pid == 0:
                os.close(0)
                os.close(1)
                time.sleep(300)
                os._exit(0)
            send(json.dumps({"type": "hello", "protocol": 1, "name": "child-%d" % pid}))
        elif mode == "close_stdout":
            hello()
            os.close(1)
        else:
            hello()
        continue
    if msg["type"] == "bye":
        break
    start = msg["start"]
    t, p = start["t"], start["p"]
    poly = [p[0], 0, p[1], 0, p[2], 0]
    if mode == "exit_mid_trial":
        sys.exit(4)
    elif mode == "garbage":
        send("this is not json")
    elif mode == "wrong_shape":
        send(json.dumps({"type": "plan", "status": "new_trajectory", "trajectory": {"breaks": [t], "coeffs": []}}))
    elif mode == "nan_coefficient":
        send('{"type": "plan", "status": "new_trajectory", "trajectory": {"breaks": [%r, %r], "coeffs": [[NaN, 0, 0, 0, 0, 0]]}}' % (t, t + 1))
    elif mode == "huge_number":
        send('{"type": "plan", "status": "new_trajectory", "trajectory": {"breaks": [%r, %r], "coeffs": [[1e999, 0, 0, 0, 0, 0]]}}' % (t, t + 1))
    elif mode == "past_start":
        send(json.dumps({"type": "plan", "status": "new_trajectory", "trajectory": {"breaks": [t - 1.0, t + 1.0], "coeffs": [poly]}}))
    elif mode == "huge_line":
        chunk = "x" * (1 << 20)
        try:
            for _ in range(100):
                sys.stdout.write(chunk)
            sys.stdout.write("\n")
            sys.stdout.flush()
        except BrokenPipeError:
            sys.exit(0)
    elif mode == "never_answers":
        time.sleep(300)
    elif mode == "endless_stderr":
        block = "e" * 65536 + "\n"
        try:
            for _ in range(80):
                sys.stderr.write(block)
            sys.stderr.flush()
        except BrokenPipeError:
            pass
        send(json.dumps({"type": "plan", "status": "keep"}))
    elif mode == "close_stdout":
        time.sleep(300)
    else:
        send(json.dumps({"type": "plan", "status": "keep"}))
