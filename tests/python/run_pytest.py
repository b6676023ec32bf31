#!/usr/bin/env python3
"""Runs one pytest file of tests/python with the project's virtual environment, where make python
installs the module:

    tests/python/run_pytest.py ROOT RT_BINARY SANITIZED TEST_FILE

Exit status 77 (ctest's skip) with the reason when the module cannot be imported there: the
sanitizer builds (an ASan extension does not load into a plain python3) or no make python yet."""
import os
import subprocess
import sys

SKIP = 77


def main():
    root, rt_binary, sanitized, test_file = sys.argv[1:5]
    if sanitized == "ON":
        print("skipped: a sanitizer build's extension module does not load into a plain python3; "
              "make test runs these")
        return SKIP
    venv = os.environ.get("RT_VENV", os.path.join(root, ".venv"))
    python = os.path.join(venv, "bin", "python")
    if not os.access(python, os.X_OK):
        print(f"skipped: no virtual environment at {venv}; make python (make test runs it) makes it")
        return SKIP
    probe = subprocess.run([python, "-c", "import rt, numpy, pytest"], capture_output=True, text=True)
    if probe.returncode != 0:
        print(f"skipped: {venv} cannot import rt, numpy and pytest (run make python):\n{probe.stderr}")
        return SKIP
    env = dict(os.environ, RT_CLI=rt_binary, RT_ROOT=root, PYTHONDONTWRITEBYTECODE="1")
    return subprocess.run([python, "-m", "pytest", "-q", "-p", "no:cacheprovider", test_file],
                          cwd=root, env=env).returncode


if __name__ == "__main__":
    sys.exit(main())
