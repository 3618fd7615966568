"""Shared fixtures: paths to the read-only shared data (tests only), short-period configs, and
what keeps the suite safe in parallel (`make test` runs it in two pytest-xdist workers)."""

import os
import shutil
from pathlib import Path

import pytest
from configs import write_short_config
from filelock import FileLock
from shared_once import ENV as SHARED_DIR_ENV

REPO = Path(__file__).resolve().parents[1]
SHARED = (REPO / ".." / "shared").resolve()
#: session fixtures expensive enough that every test using them runs on one worker
HEAVY_SESSION_FIXTURES = ("real_runs", "qazvin_W_heldout")


def pytest_collection_modifyitems(config, items):
    """Under ``--dist loadgroup`` a test that uses a heavy session fixture, or a module-scoped
    fixture of its own module, runs on the worker its group goes to, so that fixture is built
    once; every other test is handed to whichever worker is free."""
    for item in items:
        info = getattr(item, "_fixtureinfo", None)
        if info is None:
            continue
        module = item.nodeid.split("::")[0]
        heavy = [n for n in HEAVY_SESSION_FIXTURES if n in info.name2fixturedefs]
        own_module = any(fd.scope == "module" and fd.baseid == module
                         for defs in info.name2fixturedefs.values() for fd in defs)
        if heavy:
            item.add_marker(pytest.mark.xdist_group(heavy[0]))
        elif own_module:
            item.add_marker(pytest.mark.xdist_group(module))


@pytest.fixture(scope="session", autouse=True)
def _isolated_worker(tmp_path_factory, worker_id):
    """Each worker (and a serial run) gets its own empty DAGSTER_HOME with the project's
    dagster.yaml, so no test writes the checkout's .dagster_home and two workers never create
    one instance's SQLite tables at once; the folder shared by the run's workers is exported for
    :func:`shared_once.shared_once`; the checkout's default signing key (var/keys, which tests
    sign and verify with) is made once, under a lock, before any test can race for it."""
    from warehouse.signing import DEFAULT_KEY_RELPATH, signing_key

    base = tmp_path_factory.getbasetemp()
    shared = base.parent if worker_id != "master" else base
    home = tmp_path_factory.mktemp("dagster_home")
    shutil.copy(REPO / ".dagster_home" / "dagster.yaml", home / "dagster.yaml")
    saved = {k: os.environ.get(k) for k in ("DAGSTER_HOME", SHARED_DIR_ENV)}
    os.environ["DAGSTER_HOME"] = str(home)
    os.environ[SHARED_DIR_ENV] = str(shared)
    with FileLock(str(shared / "signing_key.lock")):
        signing_key(REPO / DEFAULT_KEY_RELPATH, create=True)
    yield
    for k, v in saved.items():
        if v is None:
            os.environ.pop(k, None)
        else:
            os.environ[k] = v


@pytest.fixture(scope="session")
def shared_dir() -> Path:
    if not SHARED.exists():
        pytest.skip(f"shared data not found at {SHARED}")
    return SHARED


@pytest.fixture
def short_config(tmp_path) -> Path:
    """A config for a short real-weather period with its own KStore and artefacts under tmp_path."""
    return write_short_config(tmp_path)
