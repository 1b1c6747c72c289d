"""Writing files so that a reader never sees half of one, and what made them (code version,
machine, library versions). Which files a run writes, and what they hold: :mod:`mpac.runfiles`."""

from __future__ import annotations

import hashlib
import json
import os
import platform
import socket
import subprocess
import tempfile
from collections.abc import Callable
from importlib import metadata
from pathlib import Path
from typing import IO, Any


def umask() -> int:
    """The process's umask (read by setting it, the only portable way, and setting it back)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def atomic_write(path: str | Path, write: Callable[[IO], None], mode: str = "w") -> None:
    """Write to a temporary file beside ``path``, then rename it into place, readable as the
    umask says (as ``open`` would make it)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, mode) as handle:
            write(handle)
            handle.flush()
            # mkstemp makes the file 0600 whatever the umask: on a shared filesystem nobody
            # else could read a run
            os.fchmod(handle.fileno(), 0o666 & ~umask())
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def folder_problem(folder: str | Path) -> str | None:
    """Why files cannot be written in ``folder`` (made if need be), in a few words, or None: a
    file where it or a folder above it must be, or a folder that is not writable."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        return "exists and is not a directory"
    existing = next(p for p in (folder, *folder.absolute().parents) if p.exists())
    if not existing.is_dir():
        return f"{existing} is a file, not a directory"
    try:  # os.access is not to be trusted as root: try it, leaving nothing behind
        with tempfile.TemporaryFile(dir=existing):
            pass
    except OSError as exc:
        return f"is not writable ({existing}: {exc.strerror})"
    return None


def write_text(path: str | Path, text: str) -> None:
    atomic_write(path, lambda f: f.write(text))


def write_json(path: str | Path, data: Any) -> None:
    write_text(path, json.dumps(data, indent=2, sort_keys=True) + "\n")


# The workflow's outputs, not its code: rewriting a committed run (a forced rerun) or the report
# while a run trains must not mark that run's code as dirty.
OUTPUT_DIRS = ("results", "paper")


def code_version(root: Path | None = None) -> str:
    """The git commit of the code, with ``-dirty`` if files outside ``OUTPUT_DIRS`` have changes
    (untracked ones included), else the package version."""
    root = root or Path(__file__).resolve().parent.parent
    try:
        commit = _git(root, "rev-parse", "--short=12", "HEAD")
        excluded = [f":(exclude){d}" for d in OUTPUT_DIRS]
        changes = _git(root, "status", "--porcelain", "--", ".", *excluded)
        return commit + ("-dirty" if changes else "")
    except (OSError, subprocess.SubprocessError):
        return f"mpac-{metadata.version('mpac')}"


def _git(root: Path, *args: str) -> str:
    out = subprocess.run(
        ["git", *args], cwd=root, capture_output=True, text=True, timeout=10, check=True
    )
    return out.stdout.strip()


def cpu_fields() -> dict[str, str]:
    """The first processor's fields of ``/proc/cpuinfo`` (``model name``, ``flags``...); empty
    where there is none (not Linux)."""
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return {}
    fields: dict[str, str] = {}
    for line in text.split("\n\n", 1)[0].splitlines():
        key, _, value = line.partition(":")
        fields.setdefault(key.strip(), value.strip())
    return fields


# oneDNN's instruction sets with bf16 arithmetic, and the names that mean "no cap"
BF16_ISAS = ("AVX512_CORE_BF16", "AVX10_1_512", "AVX512_CORE_AMX", "AVX512_CORE_AMX_FP16",
             "AVX10_1_512_AMX", "AVX10_1_512_AMX_FP16", "ALL", "DEFAULT")  # fmt: skip
BF16_FLAGS = {"avx512_bf16", "amx_bf16"}  # /proc/cpuinfo's names for them


def native_bf16() -> bool:
    """Whether oneDNN computes bf16 natively here: the CPU has bf16 instructions and
    ``ONEDNN_MAX_CPU_ISA`` does not hold oneDNN below them. Elsewhere bf16 is emulated in fp32
    and bf16 autocast is several times slower than fp32 (``results/bench/``)."""
    cap = os.environ.get("ONEDNN_MAX_CPU_ISA") or os.environ.get("DNNL_MAX_CPU_ISA") or "ALL"
    if cap.upper() not in BF16_ISAS:
        return False
    return bool(BF16_FLAGS & set(cpu_fields().get("flags", "").split()))


def machine_info() -> dict[str, Any]:
    """What executed a run: the host, the CPU's model, the SIMD level torch's kernels dispatch
    to, and whether oneDNN computes bf16 natively (:func:`native_bf16`)."""
    import torch  # lazily: the file IO above needs none

    cpu = cpu_fields()
    return {
        "hostname": socket.gethostname(),
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpu_model": cpu.get("model name") or platform.processor() or platform.machine(),
        "cpu_vendor": cpu.get("vendor_id", ""),
        "simd": torch.backends.cpu.get_cpu_capability(),
        "native_bf16": native_bf16(),
        "cpu_count": os.cpu_count(),
        "python": platform.python_version(),
    }


def library_versions() -> dict[str, str]:
    versions = {}
    for name in ("torch", "gymnasium", "ale-py", "numpy", "hydra-core"):
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "absent"
    return versions


def file_sha256(path: str | Path) -> str:
    """The sha256 of a file's bytes, read in blocks."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def file_digests(folder: str | Path, names: tuple[str, ...]) -> dict[str, str]:
    """``{name: sha256}`` of the files of ``folder`` that a run's summary vouches for."""
    return {name: file_sha256(Path(folder, name)) for name in names if Path(folder, name).exists()}


def demos_digest(path: str | Path) -> str:
    """What a demonstration file holds, by content: the digest of its arrays that its ``meta``
    records (:mod:`mpac.demos`), not of the file, whose ``created_at`` differs at each remake."""
    import numpy as np  # lazily: the file IO above needs none

    with np.load(path) as npz:
        return json.loads(npz["meta"].tobytes().decode())["sha256"]
