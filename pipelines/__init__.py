"""The Dagster layer: definitions, jobs, schedules, sensors, resources, settings and the CLI.

Every process of the product (the barntwin CLI, Dagster's code server, daemon and run workers)
imports this package before pyarrow allocates, so Arrow's default memory pool is chosen here:
the system allocator (malloc) unless ARROW_DEFAULT_MEMORY_POOL names another. Arrow's default
mimalloc pool kept the decode buffers of each Parquet file read resident: reading the seven
episode columns of the 5-minute weather (46 MB of values) raised RSS by ~200 MB with mimalloc and
~110 MB with malloc (bench/bench_memory.py measures the whole run).
"""

import os

os.environ.setdefault("ARROW_DEFAULT_MEMORY_POOL", "system")
