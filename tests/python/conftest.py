# pytest set-up: import the ironkit module of this checkout's build (IRONKIT_BUILD_DIR,
# default build/), not whichever one /usr/bin/python3's path points to.
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BUILD = Path(os.environ.get("IRONKIT_BUILD_DIR", ROOT / "build"))
if not BUILD.is_absolute():
    BUILD = ROOT / BUILD
sys.path.insert(0, str(BUILD / "python"))


# Tests write only under the build tree (issue 24 item 6): tmp_path lives in
# BUILD/tests/tmp/pytest (unless --basetemp is given), and so does TMPDIR of the processes the
# tests start.
TMP = BUILD / "tests" / "tmp" / "pytest"


def pytest_configure(config):
    if not config.option.basetemp:
        config.option.basetemp = str(TMP)
    TMP.parent.mkdir(parents=True, exist_ok=True)
    os.environ["TMPDIR"] = str(TMP.parent)
