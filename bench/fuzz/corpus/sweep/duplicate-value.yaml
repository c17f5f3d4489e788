planning.latency_s: [0.05, 0.05]
