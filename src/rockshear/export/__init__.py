"""Exports of run files for other tools (VTK for ParaView). No engine imports."""
