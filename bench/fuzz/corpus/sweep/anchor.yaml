planning.latency_s: &v [0.1, 0.2]
time_limit_s: [20, 30]
