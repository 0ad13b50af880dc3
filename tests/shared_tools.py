"""Where the tests find the third-party tools and FMUs kept outside the repository.

The Modelica Reference FMUs and the FMU Compliance Checker are not part of
the project (their licences and binaries stay out of it): the tests look for
them in ``../shared`` beside the repository, else in ``/work/shared`` (the
development machine's copy), or where ``GIMBAL_SHARED`` names. Tests that
need them skip, saying which file they did not find, when none has them.
"""
import os
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _shared() -> Path:
    given = os.environ.get("GIMBAL_SHARED")
    if given:
        return Path(given)
    for candidate in (REPO.parent / "shared", Path("/work/shared")):
        if candidate.is_dir():
            return candidate
    return REPO.parent / "shared"


#: The folder of third-party tools and FMUs.
SHARED = _shared()
#: The Modelica Reference FMUs (Feedthrough, Stair, Dahlquist); GIMBAL_REFERENCE_FMUS overrides.
REFERENCE_FMUS = Path(os.environ.get("GIMBAL_REFERENCE_FMUS", SHARED / "reference-fmus"))
#: The FMU Compliance Checker; FMUCHECK overrides.
FMUCHECK = Path(os.environ.get("FMUCHECK", SHARED / "tools" / "fmuCheck.linux64"))
