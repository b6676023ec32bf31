#!/usr/bin/env python3
"""Classifies ThreadSanitizer reports (the log files TSAN_OPTIONS=log_path writes) for make tsan.

    tests/tsan_reports.py LOG...

Debian's TBB is not instrumented, so TSan cannot see TBB hand a task from the thread that starts
a parallel_for (the main thread, which then works in the arena too) to a worker: every access the
main thread made before the handover and a worker makes after it is reported as a race. Those
reports are counted and shown by their first frames; a report whose two accesses are both by
worker threads is a race between rt's own workers, printed in full, and fails (exit 1)."""
import re
import sys

ACCESS = re.compile(r"^\s*(?:Previous )?(?:[Rr]ead|[Ww]rite|[Aa]tomic \w+) of size \d+ at \S+ by "
                    r"(main thread|thread T\d+)", re.M)


def reports(text):
    return [b for b in text.split("WARNING: ThreadSanitizer:")[1:]]


def main(paths):
    handover, workers = 0, []
    for path in paths:
        with open(path, errors="replace") as f:
            for report in reports(f.read()):
                who = ACCESS.findall(report)
                if any(w == "main thread" for w in who) or not who:
                    handover += 1
                else:
                    workers.append(report.split("SUMMARY:")[0])
    for report in workers:
        print("WARNING: ThreadSanitizer:" + report)
    print(f"tsan: {handover} reports pair the main thread with a worker (TBB's uninstrumented "
          f"handover), {len(workers)} pair two workers")
    return 1 if workers else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
