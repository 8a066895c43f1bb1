"""``ibfsi sweep --emit slurm``: a sweep directory plus DIR/sweep.slurm, a Slurm job array
with one task per point (collected afterwards by ``ibfsi gather``).

A task cut short must not lose its work.  The script

* asks Slurm for SIGTERM ``[slurm] signal_seconds`` (default 120 s) before the time
  limit (``#SBATCH --signal=B:TERM@120``) and ``exec``s ``ibfsi run``, so the run itself
  receives it, writes its checkpoint and exits as interrupted (status 130);
* is requeued after a preemption or a node failure (``#SBATCH --requeue``; set
  ``[slurm] requeue = false`` where the site forbids it);
* resumes a point that has a checkpoint (``ibfsi run --resume``) and starts one that
  has none (``--overwrite``: only a partial run without a checkpoint is thrown away);
  a completed point is skipped.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..io import output
from ..io.case import Case
from .rundir import prepare
from .spec import Sweep


def slurm_script(sweep: Sweep, out: Path, n: int, threads: int | None = None) -> str:
    out = Path(out).resolve()
    s = sweep.slurm
    cpus = threads or s.get("cpus_per_task", 1)
    array = f"0-{n - 1}" + (f"%{s['max_parallel']}" if s.get("max_parallel") else "")
    lines = ["#!/bin/bash",
             f"# ibfsi sweep {sweep.name}: {n} points from {sweep.path}",
             "# submit:   sbatch " + str(out / "sweep.slurm"),
             "# collect:  ibfsi gather " + str(out),
             f"#SBATCH --job-name={s.get('job_name', 'ibfsi-' + sweep.name)}",
             f"#SBATCH --array={array}",
             f"#SBATCH --cpus-per-task={cpus}",
             f"#SBATCH --output={out}/logs/%A_%a.out"]
    for key, opt in (("partition", "partition"), ("account", "account"), ("time", "time"), ("mem", "mem")):
        if key in s:
            lines.append(f"#SBATCH --{opt}={s[key]}")
    lines.append(f"#SBATCH --signal=B:TERM@{int(s.get('signal_seconds', 120))}")
    if s.get("requeue", True):
        lines.append("#SBATCH --requeue")
    for extra in s.get("extra", []):
        lines.append(f"#SBATCH {extra}")
    lines += ["", "set -eu"]
    lines += list(s.get("setup", []))
    lines += [f'DIR="{out}"',
              'P="$DIR/points/$(printf %04d $SLURM_ARRAY_TASK_ID)"',
              'if grep -qs \'"status": "completed"\' "$P/summary.json"; then',
              '    echo "point $SLURM_ARRAY_TASK_ID already completed"; exit 0',
              "fi",
              'T="--quiet --threads ${SLURM_CPUS_PER_TASK:-' + str(cpus) + '}"',
              'if [ -f "$P/checkpoint.npz" ]; then',
              '    echo "point $SLURM_ARRAY_TASK_ID: resuming from its checkpoint"',
              '    exec ibfsi run --resume "$P" $T',
              "fi",
              'exec ibfsi run "$DIR/points/$(printf %04d $SLURM_ARRAY_TASK_ID)/case.toml" --out "$P" '
              "--overwrite $T",
              ""]
    return "\n".join(lines)


def emit_slurm(sweep: Sweep, out: Path, cases: list[Case], threads: int | None = None) -> Path:
    """Write DIR/points/NNNN/case.toml (+ point.json) for each point and DIR/sweep.slurm."""
    out = Path(out)
    cpus = threads or sweep.slurm.get("cpus_per_task", 1)
    for t in prepare(sweep, out, cases, threads=cpus):
        if t["action"] != "skip":
            (t["dir"] / "failure.json").unlink(missing_ok=True)  # an earlier local attempt's
    (out / "logs").mkdir(parents=True, exist_ok=True)
    path = out / "sweep.slurm"
    output.atomic_write_text(path, slurm_script(sweep, out, len(cases), threads=cpus))
    os.chmod(path, 0o755)
    return path
