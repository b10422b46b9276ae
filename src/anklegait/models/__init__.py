"""Gait recognition: estimators from the six shank IMU signals to phase, speed and the ankle."""
