"""Importing real recordings in OpenSim form (IK ``.mot``, ``.osim`` model, GRF) and C3D."""

from anklegait.data.opensim.importer import (
    ImportOptions,
    ImportResult,
    import_manifest,
    import_specs,
    import_trial,
)
from anklegait.data.opensim.manifest import TrialSpec, read_manifest
from anklegait.data.opensim.storage import Storage, read_storage

__all__ = [
    "ImportOptions",
    "ImportResult",
    "Storage",
    "TrialSpec",
    "import_manifest",
    "import_specs",
    "import_trial",
    "read_manifest",
    "read_storage",
]
