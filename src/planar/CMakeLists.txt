# Planar-region filter (paper §4.5); sources are added here once they exist.
