"""A large one-minute weather file is read in bounded memory: a subprocess under a data-segment
rlimit reads it (the issue: a 4.3 M-row file needed 4.99 GB, about 1.2 kB per row).

The limit is set from what the read must hold: the frame it returns (14 columns, ~120 bytes per
row) twice over (the chunks' typed parts, then their concatenation), as much again for the
allocator's reservations and fragmentation, and 160 MB for one chunk of work (50,000 rows x 8
fields of ~60-byte Python strings, the solar-position temporaries of the GHI estimate). For
400,000 rows that is 343 MB above the child's imports. Holding the whole file as Python strings
(one object per field plus row lists, ~1.2 kB per row: 470 MB here) does not fit.
"""

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]
ROWS = 400_000
FRAME_BYTES_PER_ROW = 120

CHILD = """
import resource, sys
sys.path.insert(0, {repo!r})
from pathlib import Path
from models.weather.pipeline import ChainParams, read_files

def vm_data_bytes():
    for line in open("/proc/self/status"):
        if line.startswith("VmData:"):
            return int(line.split()[1]) * 1024

budget = {budget}
limit = vm_data_bytes() + budget
resource.setrlimit(resource.RLIMIT_DATA, (limit, limit))
df = read_files([Path({path!r})], ChainParams(format="normalized_csv"))
assert len(df) == {rows}, len(df)
print("rows", len(df), "frame_mb", round(df.memory_usage(deep=True).sum() / 2**20))
"""


@pytest.fixture(scope="module")
def minute_file(tmp_path_factory) -> Path:
    sys.path.insert(0, str(REPO / "bench"))
    from bench_weather_read_memory import write_minute_file

    path = tmp_path_factory.mktemp("w") / "minute.csv"
    write_minute_file(path, ROWS)
    return path


def _read_under_limit(path: Path, budget: int) -> subprocess.CompletedProcess:
    code = CHILD.format(repo=str(REPO), path=str(path), budget=budget, rows=ROWS)
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600,
                          check=False)


@pytest.mark.slow
def test_one_minute_file_is_read_within_its_memory_budget(minute_file):
    budget = 4 * ROWS * FRAME_BYTES_PER_ROW + 160 * 2**20
    out = _read_under_limit(minute_file, budget)
    assert out.returncode == 0, out.stderr[-2000:]
    assert f"rows {ROWS}" in out.stdout
