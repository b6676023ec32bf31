"""Runs every shell command of the README's and the docs' code blocks as written, so that no
example can rot.

usage: doc_commands_test.py SOURCE_DIR BUILD_DIR

What runs: each line of every ```sh block in README.md, docs/*.md, scenes/models/README.md and
tests/reference/README.md (a trailing `# comment` dropped, `\\` continuing a line). Blocks without
`sh` are synopses or sample output and are not run. Each command runs with bash in a scratch copy
of the repository's root: `build` links to BUILD_DIR, `scenes` to the source's scenes/, an empty
tests/reference/ and out/ are there to write into, and `../shared` links to the source's
../shared when that exists (a command naming ../shared is skipped with a message otherwise).

Rules:
- Placeholders: a JSON block that follows the words "Save this as `NAME`" is written to NAME
  before any command runs; that is how a command names a file the docs ask the reader to make.
- `make` runs the source's Makefile with BUILD set to BUILD_DIR. Only `make render`,
  `make install` and `make uninstall` are run: every other target is a build, test or benchmark
  of its own (`make test`, `make bench`, ...) and is excepted.
- A command must not start with a bare `rt`: the binary is build/rt (or an installed path).
- `mpirun` (after any VAR=value words) is skipped with a message where the build has no MPI module
  (Open MPI was not found) or mpirun is not installed.
- A path under /tmp/ (an install prefix, say) is moved into the scratch folder, so that the test
  never touches a real /tmp/rt-install nor races another run of itself.
Every command must exit 0.
"""
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time

DOCS = ["README.md", "docs/*.md", "scenes/models/README.md", "tests/reference/README.md"]
RUN_MAKE_TARGETS = {"render", "install", "uninstall"}
TIMEOUT_SECONDS = 900


def doc_files(source):
    import glob
    files = []
    for pattern in DOCS:
        files += sorted(glob.glob(os.path.join(source, pattern)))
    return files


def blocks(text):
    """(info string, body, text before the block) for every fenced block."""
    for m in re.finditer(r"^```([^\n`]*)\n(.*?)^```", text, re.S | re.M):
        yield m.group(1).strip(), m.group(2), text[:m.start()]


def commands(body):
    lines, pending = [], ""
    for raw in body.splitlines():
        line = pending + raw
        if line.rstrip().endswith("\\"):
            pending = line.rstrip()[:-1] + " "
            continue
        pending = ""
        line = re.sub(r"(^|\s)#.*$", "", line).strip()  # a comment, not a '#' inside a word
        if line:
            lines.append(line)
    return lines


def placeholder(before):
    m = re.search(r"Save this as `([^`]+)`[^\n]*\n?[^\n]*$", before.rstrip())
    return m.group(1) if m else None


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    source, build = (os.path.abspath(a) for a in sys.argv[1:])
    shared = os.path.join(os.path.dirname(source), "shared")
    failures, ran, skipped = [], 0, []
    with tempfile.TemporaryDirectory() as tmp:
        root = os.path.join(tmp, "repo")
        os.makedirs(os.path.join(root, "tests", "reference"))
        os.makedirs(os.path.join(root, "out"))
        os.symlink(build, os.path.join(root, "build"))
        os.symlink(os.path.join(source, "scenes"), os.path.join(root, "scenes"))
        if os.path.isdir(shared):
            os.symlink(shared, os.path.join(tmp, "shared"))
        todo = []
        for path in doc_files(source):
            rel = os.path.relpath(path, source)
            with open(path, encoding="utf-8") as f:
                text = f.read()
            for info, body, before in blocks(text):
                name = placeholder(before)
                if info == "json" and name:
                    with open(os.path.join(root, name), "w", encoding="utf-8") as out:
                        out.write(body)
                if info in ("sh", "bash", "shell"):
                    todo += [(rel, c) for c in commands(body)]
        for rel, command in todo:
            # The command as written, its /tmp/ paths moved (before the source or build paths,
            # which may lie under /tmp themselves, join it).
            command = re.sub(r"(?<![\w.])/tmp/", tmp + "/tmp/", command)
            words = shlex.split(command)
            if words[0] == "rt":
                failures.append(f"{rel}: `{command}`: names a bare `rt`; the binary is build/rt")
                continue
            if words[0] == "make":
                targets = [w for w in words[1:] if "=" not in w and not w.startswith("-")]
                if not targets or any(t not in RUN_MAKE_TARGETS for t in targets):
                    skipped.append(f"{rel}: `{command}` (a build, test or benchmark target)")
                    continue
                command = (f"make --no-print-directory -f {shlex.quote(source)}/Makefile "
                           f"BUILD={shlex.quote(build)} " + command[len("make"):].strip())
            program = next((w for w in words if "=" not in w), "")
            if program == "mpirun" and not (
                    shutil.which("mpirun") and os.path.exists(os.path.join(build, "lib", "rt", "librt_mpi.so"))):
                skipped.append(f"{rel}: `{command}` (this build has no MPI module, or mpirun is absent)")
                continue
            if "../shared" in command and not os.path.isdir(shared):
                skipped.append(f"{rel}: `{command}` (../shared is absent)")
                continue
            t0 = time.monotonic()
            try:
                r = subprocess.run(["bash", "-c", command], cwd=root, capture_output=True,
                                   text=True, timeout=TIMEOUT_SECONDS)
                status, err = r.returncode, (r.stderr or r.stdout)[-2000:]
            except subprocess.TimeoutExpired:
                status, err = "timeout", f"over {TIMEOUT_SECONDS} s"
            ran += 1
            print(f"{time.monotonic() - t0:7.2f} s  exit {status}  {rel}: {command}")
            if status != 0:
                failures.append(f"{rel}: `{command}` exited {status}:\n{err}")
    for s in skipped:
        print("skipped:", s)
    if ran < 10:
        failures.append(f"only {ran} commands found and run: the parser missed the docs' blocks")
    for f in failures:
        print("FAILED:", f)
    print(f"{ran} commands run, {len(skipped)} skipped, {len(failures)} failed")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
