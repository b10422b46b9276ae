"""Hardware: protocols, devices, transports, simulated devices and the safe control loop.

See ``docs/hardware.md``. Protocol modules are pure (bytes in, typed values out); devices are
context managers with ``start/stop/update``; the loop ties estimator, controller and motor.
"""
