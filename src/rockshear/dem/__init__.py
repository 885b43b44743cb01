"""The DEM engine: rigid clumps of spheres, planar walls, the linear contact model."""
