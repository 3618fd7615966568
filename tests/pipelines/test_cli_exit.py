"""The console entry point's exit code when a command returns a value (``evaluate`` returns its
table): 0, not a crash on the value's truth (found by bench/reproduce_window.py: `barntwin
evaluate` wrote its results, then exited 1 with "truth value of a DataFrame is ambiguous")."""

import pandas as pd
import pytest

from pipelines import cli


@pytest.mark.parametrize("value", [pd.DataFrame({"a": [1, 2]}), None, "text"])
def test_a_returned_value_exits_0(monkeypatch, value):
    monkeypatch.setattr(cli, "app", lambda standalone_mode=False: value)
    with pytest.raises(SystemExit) as e:
        cli.main()
    assert e.value.code == 0


def test_a_returned_code_is_kept(monkeypatch):
    monkeypatch.setattr(cli, "app", lambda standalone_mode=False: 3)
    with pytest.raises(SystemExit) as e:
        cli.main()
    assert e.value.code == 3
