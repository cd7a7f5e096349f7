"""Type hints of the native module (Rust, PyO3). Use the functions of :mod:`retarder`."""

from typing import List, Optional, Tuple


__version__: str

def load(kind: str, value: str, sets: List[str]) -> Tuple[str, List[str], List[str]]:
    """Loads and checks a scenario: (scenario JSON, warnings, explicitly set keys)."""

def parameters(kind: str, value: str, sets: List[str]) -> List[Tuple[str, str, str, bool]]:
    """Every parameter the scenario uses: (key, value text, unit, set explicitly)."""

def simulate(kind: str, value: str, sets: List[str], rows: bool = True) -> dict:
    """Runs a scenario: name, level, columns, arrays (List[np.ndarray]), summary (JSON text),
    scenario (JSON text), warnings, report."""

def summaries(
    kind: str, value: str, base: List[str], points: List[List[str]], threads: int = 0
) -> List[Tuple[Optional[str], Optional[str]]]:
    """One run per point: (summary JSON, None) or (None, error), in order."""

def run_tool(tool: str, kind: str, value: str, sets: List[str], out_dir: str, options: str) -> Tuple[str, str]:
    """Runs a tool into a folder: (report, folder)."""

def sweep_plan(varies: List[str], zip: bool = False) -> Tuple[List[str], List[List[str]], List[List[str]]]:
    """A sweep's plan: (keys, per run its key=value overrides, per run its values)."""

def studies() -> List[Tuple[str, str]]:
    """The paper's studies: (name, description)."""
