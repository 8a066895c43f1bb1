"""One preflight: every check a run makes before it touches its directory or allocates.

``check(case)`` runs, in order, and raises :class:`ibfsi.errors.CaseError` at the first that
fails (the message names the key):

1. the kernel library (``backend.kernels``), selected before anything imports a kernel module;
2. the time step against the stability estimate (:mod:`ibfsi.stability`);
3. the peak-memory estimate against the memory available (:mod:`ibfsi.memory`);
4. a user mesh file's checks (:mod:`ibfsi.io.mesh_check`), whose warnings it returns;
5. a structure the run can couple to the fluid (a plate, ``structure.kind = "plate"``, has its
   modes in vacuum, ``ibfsi modes``, but no coupling to the fluid yet);
6. the disk the fluid fields will take (``output.fields_every``; :func:`ibfsi.memory.disk_note`):
   printed, with a warning when it exceeds the free space of the run directory.

The case's own cross-checks (keys that involve each other) ran when it was validated
(:func:`ibfsi.io.case.validate`).
"""

from __future__ import annotations

from . import kernel_lib
from .errors import CaseError


def check(case, out_dir=None) -> list[str]:
    """Run the preflight checks; returns the lines to print, warnings and the disk estimate of
    the fluid fields (CaseError on failure).  ``out_dir``: the run directory (for its free space)."""
    if case.data["structure"]["kind"] == "plate":
        raise CaseError([f"{case.source}: [structure] kind: 'plate' gives natural modes in vacuum "
                         f"(`ibfsi modes {case.source}`) but is not coupled to the fluid yet; for a "
                         f"strip in a fluid use kind = 'rod' (its markers span the width in 3D)"])
    try:
        kernel_lib.select(case.backend.kernels)
    except ValueError as e:
        raise CaseError([str(e)]) from None
    from .stability import check_time_step

    check_time_step(case)
    from .memory import check as check_memory

    check_memory(case)
    from .io.mesh_check import check_case_mesh

    warnings = list(check_case_mesh(case))
    from .memory import disk_note

    return warnings + disk_note(case, out_dir)
