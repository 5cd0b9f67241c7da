"""legged-waiter's episodes, campaigns, measurements and the ``waiter`` command line.

This package's ``__init__`` stays light (no MuJoCo, Pinocchio or CasADi): the command line's help
and ``--version`` are read from here without loading the simulator.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

CONFIG_DIR = Path(__file__).resolve().parent / "configs"
"""The shipped run configs and campaign files (``benchmarks/configs/*.toml``)."""


def shipped_campaigns() -> list[str]:
    """The names ``waiter campaign`` takes: the shipped files with a ``[campaign]`` table (the others,
    such as ``perturbations.toml`` and ``paper_feet.toml``, are run configs that campaigns build on)."""
    names = []
    for f in sorted(CONFIG_DIR.glob("*.toml")):
        try:
            if "campaign" in tomllib.loads(f.read_text()):
                names.append(f.stem)
        except (OSError, tomllib.TOMLDecodeError):
            continue
    return names
