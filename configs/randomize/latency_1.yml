# One control period of actuation latency in every episode, nothing else randomized (docs/results.md: EEDelta at half speed)
latency: [1, 1]
