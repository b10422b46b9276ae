"""Architecture names, kept free of torch so the command line starts without importing it."""

ARCHS: tuple[str, ...] = ("paper", "ours")
DEFAULT_ARCH = "ours"
