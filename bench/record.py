"""Record a bench run: its command, commit, host, date and figures, as JSON the docs' tables are built from.

    python bench/record.py main_job -- python bench/main_job.py
    python bench/record.py eye_speed -- python bench/eye_speed.py --run outputs/all/<job>/where

Runs the command after ``--`` from the repository's root, passing its output through, and keeps every
line of its standard output that is a JSON object: those are the figures (each bench prints one JSON line
per row of its table). When the command succeeds it writes ``bench/records/<name>.json`` (atomically):

- ``command``: the command as given, ``commit``: ``git rev-parse HEAD``, ``dirty``: whether tracked files
  differed from it (a dirty run is refused unless ``--allow-dirty``, since its commit would not say what ran);
- ``host``: CPU model, the SIMD flags that decide the products' speed, cores, load average before and after,
  the share of CPU time stolen by the hypervisor, Python and PyTorch versions;
- ``date`` (UTC, ISO 8601), ``seconds`` (wall time) and ``rows``: the JSON lines, in order.

The docs hook ``docs/hooks/includes.py`` turns a page's ``<!-- record: <name> ... -->`` marker into a table
of these rows, and the README's figures are generated from the same files (``--readme``).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.contention import cpu_times  # noqa: E402  (bench/ is a folder of scripts, not a package)
from dockbot.outputs import write_json  # noqa: E402

RECORDS = ROOT / "bench" / "records"
# The CPU flags that decide which kernels PyTorch's CPU products use.
THREAD_VARIABLES = ("OMP_NUM_THREADS", "MKL_NUM_THREADS")
SIMD_FLAGS = ("sse4_2", "avx", "avx2", "fma", "avx512f", "avx512_bf16", "amx_tile", "asimd", "sve")


def git(*arguments: str) -> str:
    """The stripped output of ``git <arguments>`` in the repository (empty when git fails)."""
    result = subprocess.run(["git", *arguments], cwd=ROOT, capture_output=True, text=True)
    return result.stdout.strip() if result.returncode == 0 else ""


def cpu_facts() -> dict:
    """The CPU's model name and the SIMD flags of :data:`SIMD_FLAGS` it has, from /proc/cpuinfo."""
    model, flags = platform.processor() or platform.machine(), set()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            if key.strip() == "model name" and value.strip():
                model = value.strip()
            elif key.strip() in ("flags", "Features"):
                flags.update(value.split())
    except OSError:
        pass
    return {"cpu": model, "simd": [flag for flag in SIMD_FLAGS if flag in flags]}


def run_recorded(name: str, command: list[str], allow_dirty: bool = False, folder: Path = RECORDS) -> dict:
    """Run ``command``, pass its output through, and write and return its record ``<folder>/<name>.json``."""
    dirty = bool(git("status", "--porcelain", "--untracked-files=no"))
    if dirty and not allow_dirty:
        raise SystemExit(
            "error: tracked files differ from HEAD, so the record's commit would not say what ran "
            "(commit first, or pass --allow-dirty)"
        )
    folder.mkdir(parents=True, exist_ok=True)  # before the run: a bench of an hour must not end unwritable
    load_before, (total_before, steal_before) = os.getloadavg()[0], cpu_times()
    started = time.perf_counter()
    date = datetime.now(timezone.utc).replace(microsecond=0).isoformat()
    rows = []
    # "python" runs as this interpreter, so a bench recorded from a venv runs in it.
    executable = [sys.executable, *command[1:]] if command[0] in ("python", "python3") else command
    with subprocess.Popen(executable, cwd=ROOT, stdout=subprocess.PIPE, text=True) as process:
        for line in process.stdout:
            sys.stdout.write(line)
            stripped = line.strip()
            if stripped.startswith("{"):
                try:
                    row = json.loads(stripped)
                except ValueError:
                    continue
                if isinstance(row, dict):
                    rows.append(row)
    if process.returncode != 0:
        raise SystemExit(f"error: {' '.join(command)} exited with {process.returncode}; no record written")
    if not rows:
        raise SystemExit(f"error: {' '.join(command)} printed no JSON line; no record written")
    total_after, steal_after = cpu_times()
    record = {
        "name": name,
        # The thread settings a command line does not show.
        "command": " ".join([*(f"{key}={os.environ[key]}" for key in THREAD_VARIABLES if key in os.environ), *command]),
        "commit": git("rev-parse", "HEAD"),
        "dirty": dirty,
        "date": date,
        "seconds": round(time.perf_counter() - started, 1),
        "host": {
            **cpu_facts(),
            "cores": os.cpu_count(),
            "load_before": round(load_before, 2),
            "load_after": round(os.getloadavg()[0], 2),
            "steal_share": round((steal_after - steal_before) / max(total_after - total_before, 1), 3),
            "python": platform.python_version(),
            "torch": _torch_version(),
        },
        "rows": rows,
    }
    write_json(folder / f"{name}.json", record)
    print(f"recorded {len(rows)} rows in {folder / f'{name}.json'}", file=sys.stderr)
    return record


def _torch_version() -> str:
    try:
        import torch
    except ImportError:
        return ""
    return torch.__version__


def main(argv: list[str] | None = None) -> None:
    """Parse ``[options] NAME -- COMMAND...`` and record the command's run."""
    argv = sys.argv[1:] if argv is None else argv
    split = argv.index("--") if "--" in argv else len(argv)
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0], usage="%(prog)s [options] NAME -- COMMAND...")
    parser.add_argument("name", help="the record's name: bench/records/<name>.json")
    parser.add_argument("--allow-dirty", action="store_true", help="record even when tracked files differ from HEAD")
    parser.add_argument("--out", type=Path, default=RECORDS, help="the records' folder (default: bench/records)")
    args, command = parser.parse_args(argv[:split]), argv[split + 1 :]
    if not command:
        parser.error("give the bench's command after --")
    if not args.name.replace("_", "").replace("-", "").isalnum():
        parser.error(f"record name {args.name!r}: letters, digits, '_' and '-' only")
    run_recorded(args.name, command, allow_dirty=args.allow_dirty, folder=args.out)


if __name__ == "__main__":
    main()
