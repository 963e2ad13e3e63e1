"""Building the FMUs: stage the project's packages, hand them to pythonfmu / pythonfmu3, write the .fmu.

The FMU carries the brain's code (``brain``, ``lookreach``, ``fmu``) in its ``resources`` folder, which pythonfmu puts
first on ``sys.path`` when it loads the unit, so a unit runs wherever it is copied to. It does not carry Python: the
pythonfmu binary takes the Python C API from the hosting process (a Python host: fmpy, libcosimpy, ecospy), and that
Python needs numpy, opencv-python-headless, threadpoolctl and pyfftw (the brain's run-time dependencies).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
import zipfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from fmu.brain_unit import SHIPPED_MAPS

ROOT = Path(__file__).resolve().parent.parent
#: The packages the unit imports at run time.
PACKAGES = ("brain", "lookreach", "fmu")
FMU_NAMES = {2: "LookReachBrain.fmu", 3: "LookReachBrain3.fmu"}


class BuildError(RuntimeError):
    pass


@dataclass(frozen=True)
class BuildResult:
    path: Path
    fmi: int
    maps: Path | None
    #: What a host sees of a rejected call: "error" (fmi2Error / fmi3Error) or "discard" (FMI 2 only: pythonfmu's own
    #: statuses, fmi2OK from the call and fmi2Discard from the refused step; for hosts that abort on fmi2Error).
    bad_input: str = "error"


def _stage_package(src: Path, dest: Path, skip: set[str]) -> None:
    """Copy a package's Python sources (no caches, no build artefacts)."""
    for f in sorted(src.rglob("*.py")):
        rel = f.relative_to(src)
        if "__pycache__" in rel.parts or str(rel) in skip:
            continue
        (dest / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(f, dest / rel)


BAD_INPUT = ("error", "discard")


def _check_request(fmi: int, maps: str | Path | None, bad_input: str) -> Path | None:
    """Refuse a build that would fail (BuildError naming the reason) before anything is written; the maps path."""
    if fmi not in FMU_NAMES:
        raise BuildError(f"--fmi must be 2 or 3, got {fmi}")
    if bad_input not in BAD_INPUT:
        raise BuildError(f"--bad-input must be one of {', '.join(BAD_INPUT)}, got {bad_input!r}")
    if fmi == 3 and bad_input != "error":
        raise BuildError("--bad-input discard is for FMI 2 only: the FMI 3 unit always returns fmi3Error")
    if maps is None:
        return None
    # Refuse a file the brain would refuse at run time (corrupted, other architecture) now, not in the host.
    from brain.controller import Brain, BrainConfig
    from brain.maps import MapsError

    try:
        Brain(BrainConfig()).load_maps(Path(maps))
    except MapsError as err:
        raise BuildError(str(err)) from None
    return Path(maps)


def _make_folder(path: Path) -> None:
    path.mkdir(parents=True, exist_ok=True)


def build(
    out_dir: str | Path,
    fmi: int = 2,
    maps: str | Path | None = None,
    bad_input: str = "error",
    make_folder: Callable[[Path], object] = _make_folder,
) -> BuildResult:
    """Build the FMI ``fmi`` (2 or 3) unit into ``out_dir``; ``maps`` (a file from Brain.save_maps) is shipped as
    the unit's default learned maps (the ``maps_path`` parameter still overrides it). ``bad_input`` chooses the
    status of a rejected call (see :class:`BuildResult`; fmu/README.md, "Bad input"). The request is checked first;
    only then does ``make_folder`` make ``out_dir`` (``lookreach fmu build`` passes one that also checks it can be
    written), so a refused build leaves no folder behind."""
    maps_path = _check_request(fmi, maps, bad_input)
    out_dir = Path(out_dir)
    make_folder(out_dir)

    script = "slave2.py" if fmi == 2 else "slave3.py"
    with tempfile.TemporaryDirectory(prefix="lookreach_fmu_") as tmp:
        stage = Path(tmp) / "stage"
        for pkg in PACKAGES:
            # The script itself is the FMU's top-level module; the fmu package carries everything else.
            _stage_package(ROOT / pkg, stage / pkg, skip={script} if pkg == "fmu" else set())
        entry = Path(tmp) / script
        shutil.copy2(ROOT / "fmu" / script, entry)
        extra = [stage / pkg for pkg in PACKAGES]
        if maps_path is not None:
            (stage / SHIPPED_MAPS).parent.mkdir(parents=True)
            shutil.copy2(maps_path, stage / SHIPPED_MAPS)
            extra.append(stage / SHIPPED_MAPS.parent)
        built_dir = Path(tmp) / "out"
        options = dict(
            needsExecutionTool=True,
            canHandleVariableCommunicationStepSize=True,
            canBeInstantiatedOnlyOncePerProcess=False,
        )
        if fmi == 2:
            from pythonfmu.builder import FmuBuilder

            built = FmuBuilder.build_FMU(
                entry,
                dest=built_dir,
                project_files=extra,
                canGetAndSetFMUstate=True,
                canSerializeFMUstate=True,
                **options,
            )
        else:
            from pythonfmu3.builder import FmuBuilder as Fmu3Builder

            built = Fmu3Builder.build_FMU(
                entry,
                dest=built_dir,
                project_files=extra,
                canGetAndSetFMUState=True,
                canSerializeFMUState=True,
                **options,
            )
        if fmi == 2 and bad_input == "error":
            _add_status_shim(Path(built), Path(tmp))
        target = out_dir / FMU_NAMES[fmi]
        shutil.move(str(built), target)
    _check(target)
    return BuildResult(path=target, fmi=fmi, maps=maps_path, bad_input=bad_input)


def _add_status_shim(fmu: Path, tmp: Path) -> None:
    """Put the front library of fmu/status_shim.c in front of pythonfmu's linux64 binary, so a rejected call returns
    fmi2Error instead of fmi2OK / fmi2Discard. Compiled with ``$CC`` (else ``cc``). Other platforms' binaries are left
    as pythonfmu built them (pythonfmu's statuses)."""
    model_id = FMU_NAMES[2].removesuffix(".fmu")
    inner_name = f"binaries/linux64/{model_id}.so"
    with zipfile.ZipFile(fmu) as z:
        if inner_name not in z.namelist():
            raise BuildError(f"pythonfmu built no {inner_name}")
    compiled = tmp / f"{model_id}.so"
    cc = os.environ.get("CC", "cc")
    cmd = [
        cc,
        "-shared",
        "-fPIC",
        "-O2",
        "-fvisibility=hidden",
        "-o",
        str(compiled),
        str(ROOT / "fmu" / "status_shim.c"),
        "-ldl",
    ]
    try:
        subprocess.run(cmd, check=True, capture_output=True, text=True)
    except (OSError, subprocess.CalledProcessError) as err:
        detail = err.stderr.strip() if isinstance(err, subprocess.CalledProcessError) else str(err)
        raise BuildError(
            f"compiling the FMI 2 unit's front library failed ({' '.join(cmd)}: {detail}); install a C "
            "compiler or set CC, or build with --bad-input discard"
        ) from None
    rebuilt = tmp / "with_shim.fmu"
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(rebuilt, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == inner_name:
                dst.writestr(f"binaries/linux64/{model_id}_pythonfmu.so", data)
                dst.write(compiled, inner_name)
            else:
                dst.writestr(item, data)
    shutil.move(str(rebuilt), fmu)


def _check(path: Path) -> None:
    """The unit must carry the packages it imports (a missing one would only show in the host)."""
    with zipfile.ZipFile(path) as z:
        names = set(z.namelist())
    for pkg in PACKAGES:
        if f"resources/{pkg}/__init__.py" not in names:
            raise BuildError(f"{path}: resources/{pkg} missing")
