"""Drawing helpers of the scene: map furniture (scale bar, north arrow, legend, credits, wind)."""
