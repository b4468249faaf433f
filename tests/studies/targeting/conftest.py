"""One small simulated targeting study, shared by the package's tests that only read it.

Run, analyzed and reported once (``short_study.run_short_study``): ``test_study.py`` checks
what each verb returned, ``test_logs.py`` re-reads its logs. A test must not write into its
folder: copy what it changes.
"""

from __future__ import annotations

import pytest

from .short_study import ShortStudy, run_short_study


@pytest.fixture(scope="package")
def short_study(tmp_path_factory: pytest.TempPathFactory) -> ShortStudy:
    return run_short_study(tmp_path_factory.mktemp("study"))
