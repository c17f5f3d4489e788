#!/usr/bin/env python3
"""wait-or-go: an honest example planner for the process route (docs/process-protocol.md).

It flies toward the goal at a cruise speed under its caps and, every cycle, predicts each tracked
obstacle at constant velocity over a short horizon. When the predicted path of the vehicle comes
within (obstacle radius + vehicle radius + margin) of an obstacle, it brakes and waits; when an
obstacle is predicted to reach the vehicle where it waits, it steps aside, away from it. It knows
nothing of the point cloud (static obstacles are not avoided): it is a floor above `straight`,
not a competitor of SPOT. Python standard library only.

Options (scenario file `options:`): cruise_fraction (of the speed cap, default 0.8),
accel_fraction (of the acceleration cap, default 0.5), horizon_s (default 3.0),
margin_m (default 0.4), wants_cloud (default false).
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import spotbench_protocol as sp  # noqa: E402

STEP_S = 0.2      # waypoint spacing [s]
PLAN_S = 4.0      # length of each trajectory [s]


def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def add(a, b):
    return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]


def scale(a, k):
    return [a[0] * k, a[1] * k, a[2] * k]


def norm(a):
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


class WaitOrGo:
    def hello(self, msg):
        ctx = msg["context"]
        opt = msg.get("options", {})
        self.radius = ctx["vehicle"]["radius_m"]
        self.cruise = float(opt.get("cruise_fraction", 0.8)) * ctx["caps"]["speed_mps"]
        self.accel = float(opt.get("accel_fraction", 0.5)) * ctx["caps"]["accel_mps2"]
        self.horizon = float(opt.get("horizon_s", 3.0))
        self.margin = float(opt.get("margin_m", 0.4))
        lo, hi = ctx["bounds"]["lo"], ctx["bounds"]["hi"]
        self.lo, self.hi = list(lo), list(hi)  # the arena: leaving it by more than the radius fails
        self.mode = None
        # wants_cloud: decode the cloud every cycle (the example does not use it; the option
        # exists to measure what a planner that does pays, bench/micro/process_bench.cpp).
        self.wants_cloud = bool(opt.get("wants_cloud", False))
        return {"name": "wait-or-go", "wants_cloud": self.wants_cloud}

    def rollout(self, start, target_velocity):
        """Points every STEP_S from the start state, velocity steered toward target_velocity(p)
        within the acceleration budget, kept inside the bounds."""
        t, p, v = start["t"], list(start["p"]), list(start["v"])
        points = [(t, p, v)]
        for _ in range(int(PLAN_S / STEP_S)):
            want = target_velocity(p)
            for i in range(3):  # slow down toward a bound instead of hitting it
                room = (self.hi[i] - p[i]) if want[i] > 0 else (p[i] - self.lo[i])
                want[i] *= min(1.0, max(0.0, room))
            dv = sub(want, v)
            n = norm(dv)
            if n > self.accel * STEP_S:
                dv = scale(dv, self.accel * STEP_S / n)
            v_new = add(v, dv)
            p_new = add(p, scale(add(v, v_new), 0.5 * STEP_S))
            for i in range(3):
                if p_new[i] < self.lo[i] or p_new[i] > self.hi[i]:
                    p_new[i] = min(max(p_new[i], self.lo[i]), self.hi[i])
                    v_new[i] = 0.0
            t, p, v = t + STEP_S, p_new, v_new
            points.append((t, p, v))
        return points

    def conflict(self, points, obstacles, t0):
        """The first obstacle predicted within reach of the rolled-out points, or None."""
        for o in obstacles:
            reach = 0.5 * (max(o["s"][0], o["s"][1]) - 0.5) + self.radius + self.margin
            for t, p, _ in points:
                if t - t0 > self.horizon:
                    break
                c = add(o["c"], scale(o["v"], t - t0))
                if math.hypot(p[0] - c[0], p[1] - c[1]) < reach:
                    return o
        return None

    def plan(self, msg):
        start, goal, t0 = msg["start"], msg["goal"], msg["t"]
        if self.wants_cloud and "cloud" in msg:
            cloud = msg["cloud"]
            sp.decode_vectors(cloud["p"], cloud["n"])
            sp.decode_vectors(cloud["v"], cloud["n"])
        obstacles = msg["obstacles"]
        to_goal = sub(goal, msg["measured"]["p"])
        if norm(to_goal) < 0.3 and norm(msg["measured"]["v"]) < 0.2:
            return self.switch("goal_reached", sp.keep)

        def go(p):
            d = sub(goal, p)
            dist = norm(d)
            speed = min(self.cruise, math.sqrt(2.0 * self.accel * dist) * 0.8)
            return scale(d, speed / dist) if dist > 1e-6 else [0.0, 0.0, 0.0]

        points = self.rollout(start, go)
        threat = self.conflict(points, obstacles, t0)
        if threat is None:
            return self.switch("initial", lambda modes: sp.waypoints(points, modes, "go"))
        wait = self.rollout(start, lambda p: [0.0, 0.0, 0.0])
        threat = self.conflict(wait, obstacles, t0)
        if threat is None:
            return self.switch("hover", lambda modes: sp.waypoints(wait, modes, "wait"))
        away = sub(start["p"], threat["c"])
        away[2] = 0.0
        n = norm(away) or 1.0
        aside = self.rollout(start, lambda p: scale(away, self.cruise / n))
        return self.switch("backup", lambda modes: sp.waypoints(aside, modes, "step aside from %d" % threat["id"]))

    def switch(self, mode, reply):
        modes = [] if mode == self.mode else [mode]
        self.mode = mode
        return reply(modes)


if __name__ == "__main__":
    sp.serve(WaitOrGo())
