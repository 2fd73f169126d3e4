"""Every test runs against its own empty data directory.

The default movement library lives in the user data folder
(``$XDG_DATA_HOME/motive/library.db`` on Linux, where the suite runs);
a test that does not choose a database must not read (or write) the one of
the person running the suite, so each test gets a fresh data directory and no
``MOTIVE_DB``. Tests that want a database set ``MOTIVE_DB`` or pass ``--db``.
"""

import pytest


@pytest.fixture(autouse=True)
def _own_data_directory(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path_factory.mktemp("xdg-data")))
    monkeypatch.delenv("MOTIVE_DB", raising=False)
