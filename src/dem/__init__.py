"""2D soft-particle DEM of vibrated granular beds (thesis ch. 2.2). In development."""
