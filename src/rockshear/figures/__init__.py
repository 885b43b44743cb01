"""Figure functions: datasets in, matplotlib Figures out (files are written at the edges)."""
