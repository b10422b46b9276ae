"""Control: the estimator contract, the middle level, the motor driver's PID and its tuning,
the fused 1 kHz servo loop, the seed's field test and the SEA stiffness sweep."""
