"""The estimator as generated C99: code generation, the host build, the Cortex-M4F cross-build
and its Unicorn emulation, and the export report."""
