# Host reconstruction (calibration, reconstruction, export, motion, server) lands here; see
# DESIGN.md. The scan package it reads is defined in common/scan.
