"""The domain of barn-twin: climate, control, growth, guidance, engine, episode, evaluation.

Numba's on-disk cache (``cache=True``) checks only the source file of each compiled function, not
the files of the functions it calls: a compiled decision kernel would go on running a changed
welfare formula or climate step from another module. The cache therefore lives in a folder named
by a digest of every source file of this package (``var/numba/<digest>``), so that any change of
the domain compiles afresh; a NUMBA_CACHE_DIR set by the caller is kept.
"""

import hashlib
import os
import sys
from pathlib import Path


def _numba_cache_dir() -> Path:
    """var/numba/<digest of models/**/*.py> beside the package."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for p in sorted(root.rglob("*.py")):
        h.update(p.relative_to(root).as_posix().encode())
        h.update(p.read_bytes())
    return root.parent / "var" / "numba" / h.hexdigest()[:16]


if "NUMBA_CACHE_DIR" not in os.environ:
    os.environ["NUMBA_CACHE_DIR"] = str(_numba_cache_dir())
    if "numba" in sys.modules:   # imported before the domain: read the folder again
        from numba.core import config

        config.reload_config()
