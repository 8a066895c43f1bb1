"""Small helpers shared by the validation tests: run a shipped case in-process."""

from pathlib import Path

from ibfsi.io.case import load_case
from ibfsi.simulation import Simulation

CASES = Path(__file__).resolve().parents[1] / "cases"


def run_case(name, out, progress=False, **overrides):
    """Run cases/<name>.toml with dotted-key overrides (``fluid__viscosity=...`` also accepted)."""
    ov = {k.replace("__", "."): v for k, v in overrides.items()}
    ov.setdefault("output.mesh_every", 0.0)
    case = load_case(CASES / f"{name}.toml", ov)
    sim = Simulation(case, Path(out), overwrite=True, progress=progress)
    summary = sim.run()
    return summary, sim
