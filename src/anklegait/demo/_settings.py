"""What the stage settings raise on a bad value."""

from __future__ import annotations

from anklegait.errors import AnkleGaitError


class DemoSettingsError(AnkleGaitError, ValueError):
    """A stage setting out of range; the message starts with the field's name."""
