planning.latency_s: [0.05, 0.1, 0.2]
planning.latency_s: [0.05, 0.1]
sensor.rate_hz: [5, 10]
