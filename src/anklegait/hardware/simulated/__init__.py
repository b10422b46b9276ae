"""Simulated devices: the device side of a pseudo-terminal, speaking the real protocols."""
