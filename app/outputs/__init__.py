"""What a run writes beyond its frames: arrival times, watch points, shore impact, scores."""
