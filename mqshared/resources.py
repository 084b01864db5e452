"""Where the bundled data files are: the one place that knows.

Owns: the directory of the ``mq_configs`` package (the repository's configs/, installed as package
data), found with importlib.resources so that an editable checkout and an installed wheel behave
alike, and the bundled scenarios by name. Must not: read the files (callers load them strictly).
"""
from __future__ import annotations

from importlib import resources
from pathlib import Path

from mqshared.names import CONTROLLERS


def config_dir() -> Path:
    """The bundled configs/ directory (a real directory: the package is never zipped)."""
    return Path(str(resources.files("mq_configs")))


def config_path(*parts: str) -> Path:
    """A bundled file, e.g. config_path("controllers", "at2fbc.yaml")."""
    return config_dir().joinpath(*parts)


def controller_variants() -> dict[str, tuple[str, Path]]:
    """Every bundled gains file by name: {name: (controller kind, path)}. A file is named after
    its controller (bc.yaml) or the controller and a variant (bc_bounded.yaml, at2fbc_noadapt.yaml)."""
    out = {}
    for p in sorted(config_path("controllers").glob("*.yaml")):
        kind = p.stem if p.stem in CONTROLLERS else next(
            (c for c in CONTROLLERS if p.stem.startswith(c + "_")), None)
        if kind is not None:
            out[p.stem] = (kind, p)
    return out


def bundled_scenarios() -> dict[str, Path]:
    """Bundled scenario files by name (the file name without .yaml), sorted."""
    folder = config_path("scenarios")
    return {p.stem: p for p in sorted(folder.glob("*.yaml"))}


def scenario_path(name_or_path: str) -> Path:
    """A scenario argument as a path: an existing file or anything path-like is itself; a bare
    name is a bundled scenario (ValueError, one line, when there is none of that name)."""
    given = Path(name_or_path)
    if given.exists() or given.suffix in (".yaml", ".yml") or len(given.parts) > 1:
        return given
    bundled = bundled_scenarios()
    if name_or_path not in bundled:
        raise ValueError(f"{name_or_path}: no such file, and no bundled scenario of that name "
                         "(mq-scenario list names them)")
    return bundled[name_or_path]
