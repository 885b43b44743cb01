"""`rockshear bench`: the engine's step rate on a fixed clump packing."""
