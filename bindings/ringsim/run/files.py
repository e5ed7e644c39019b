"""Files a user hands to ringsim, checked before any work: YAML inputs that must hold what they claim, outputs that
must be writable, and run files that must be whole.

Every refusal is a ValueError that names the file, what is wrong with it and what to do.
"""

from __future__ import annotations

import functools
import os
import struct
import tempfile
from pathlib import Path
from typing import Any

HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"  # netCDF-4 files are HDF5 files


def read_yaml(path: str | os.PathLike[str], what: str) -> Any:
    """The YAML document in `path` (`what` names it in messages: "scene file", "survey configuration"). Refuses a
    missing path, a folder, a file that is not UTF-8 text, invalid YAML, duplicate keys (YAML keeps the last one
    silently) and a file with no content (empty or only comments)."""
    import yaml

    file = Path(path)
    if not file.exists():
        raise ValueError(f"{what} {file} does not exist")
    if file.is_dir():
        raise ValueError(f"{what} {file} is a folder: give a YAML file")
    try:
        text = file.read_text(encoding="utf-8")
    except UnicodeDecodeError as err:
        raise ValueError(f"{what} {file} is not a text file (byte {err.start} is not UTF-8): give a YAML file") from err
    except OSError as err:
        raise ValueError(f"{what} {file} cannot be read: {err.strerror}") from err
    try:
        data = yaml.load(text, Loader=_unique_key_loader())  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as err:
        raise ValueError(f"{what} {file} is not valid YAML: {err}") from err
    if data is None:
        raise ValueError(f"{what} {file} is empty (no keys, only comments or nothing): give its parameters")
    return data


@functools.cache
def _unique_key_loader() -> type:
    import yaml

    class UniqueKeyLoader(yaml.SafeLoader):
        def construct_mapping(self, node: Any, deep: bool = False) -> Any:
            seen: dict[Any, Any] = {}
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=deep)
                if key in seen:
                    raise yaml.constructor.ConstructorError(
                        None,
                        None,
                        f"key {key!r} appears twice (first at line {seen[key].start_mark.line + 1}): keep one",
                        key_node.start_mark,
                    )
                seen[key] = key_node
            return super().construct_mapping(node, deep)

    return UniqueKeyLoader


def check_output(path: str | os.PathLike[str], what: str = "output") -> Path:
    """`path` as the file a command will write, refused before any work if it cannot be: empty, a folder, in a
    folder that does not exist or cannot be written (tried by creating and removing a file there)."""
    if not str(path).strip():
        raise ValueError(f"{what} '{path}' is not allowed: give a file name")
    out = Path(path)
    if out.is_dir():
        raise ValueError(f"{what} {out} is a folder: give a file name inside it")
    folder = out.parent
    if not folder.is_dir():
        raise ValueError(f"{what} folder {folder} does not exist: create it first")
    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=f".{out.name}.probe-"):
            pass
    except OSError as err:
        raise ValueError(f"{what} folder {folder} cannot be written ({err.strerror}): choose another") from err
    return out


def damaged_netcdf(path: str | os.PathLike[str]) -> str | None:
    """Why the netCDF-4 file at `path` is not whole, or None. Reads only the HDF5 superblock (a few bytes): the
    signature and the end-of-file address it records, which a truncated copy or an interrupted write falls short of.
    Damage inside an otherwise whole file is found when the file is opened."""
    file = Path(path)
    size = file.stat().st_size
    with open(file, "rb") as f:
        head = f.read(64)
    if not head.startswith(HDF5_SIGNATURE):
        return "not a netCDF-4 (HDF5) file" if head else "empty"
    version = head[8] if len(head) > 8 else -1
    if version in (2, 3) and len(head) >= 48:
        offsets = head[9]
        if offsets != 8:
            return None
        end = struct.unpack_from("<Q", head, 28)[0]
    elif version in (0, 1) and len(head) >= 56:
        if head[13] != 8:
            return None
        end = struct.unpack_from("<Q", head, 24 + (4 if version == 1 else 0) + 16)[0]
    else:
        return f"its HDF5 superblock is cut short ({size} bytes)"
    if size < end:
        return f"truncated: {size} of its {end} bytes"
    return None


def open_run(path: str | os.PathLike[str]) -> Any:
    """One run file, loaded into memory, or a ValueError naming the file and what to do when it does not open."""
    import xarray as xr

    reason = damaged_netcdf(path) if Path(path).is_file() else "missing"
    if reason is None:
        try:
            with xr.open_dataset(path) as ds:
                return ds.load()
        except (OSError, ValueError, RuntimeError, KeyError) as err:
            reason = f"{type(err).__name__}: {err}"
    raise ValueError(
        f"run file {path} does not open ({reason}): remove it and run again (snakemake recomputes a missing run)"
    )


def check_version(ds: Any, path: str | os.PathLike[str]) -> None:
    """Refuses a run file another ringsim version wrote, before its measures are read: versions differ in what a
    run file holds and means (0.2.0 counts an impact per approach of a pair, where 0.1.0 counted every contact onset,
    and added contact_rate), so one survey's gathered measures all come from one version."""
    from ringsim import _core

    written_by = str(ds.attrs.get("ringsim_version", "unknown"))
    if written_by != _core.__version__:
        raise ValueError(
            f"run file {path} was written by ringsim {written_by}, this is {_core.__version__}: a run's measures are "
            "read by the version that wrote it; remove the file and run again (snakemake recomputes a missing run)"
        )


def set_aside_damaged(folder: str | os.PathLike[str], damaged: str | os.PathLike[str]) -> list[tuple[Path, str, Path]]:
    """Moves every run file under `folder` that is not whole (:func:`damaged_netcdf`) to the same path under
    `damaged`, so that the workflow sees it missing and runs it again; returns (file, why, where it went)."""
    moved = []
    root = Path(folder)
    for path in sorted(root.rglob("*.nc")) if root.is_dir() else []:
        reason = damaged_netcdf(path)
        if reason is None:
            continue
        target = Path(damaged) / path.relative_to(root)
        target.parent.mkdir(parents=True, exist_ok=True)
        os.replace(path, target)
        moved.append((path, reason, target))
    return moved
