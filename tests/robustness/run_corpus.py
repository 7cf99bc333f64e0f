#!/usr/bin/python3
"""Replays the robustness corpus (make_corpus.py) against the ironkit CLI.

Usage: run_corpus.py IRONKIT CORPUS_DIR [--make] [NAME_SUBSTRING ...]

For each case it checks: the exit code is one of the allowed ones (1 error, 2 usage; 0 for
the few valid inputs); no signal; on failure exactly one stderr line that is not a progress
line ("[...]") or a warning, starting "ironkit COMMAND", naming the file when the case has
one, valid UTF-8 without control bytes;
peak resident memory <= 2 x the file size + ALLOWANCE_MB (and <= the case's "max_mb" when it
has one); wall time under the hard limit.
The process runs under an address-space limit (RLIMIT_AS) as a safety net against a runaway
allocation taking the machine down. Exit status 0 when every case passes."""
import concurrent.futures
import json
import os
import subprocess
import sys
import tempfile
import time

ALLOWANCE_MB = 128   # fixed allowance; measured peak of any case 48 MB (heavy libraries are opened on use)
WALL_LIMIT_S = float(os.environ.get("IRONKIT_CORPUS_WALL_S", 30))  # hard limit (target < 5 s; slack for a loaded CI machine)
AS_LIMIT = 6 << 30   # address space: catches gigabyte allocations before they succeed

binary, corpus = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
only = sys.argv[3:]
if "--make" in only:  # (re)generate the corpus first
    only.remove("--make")
    subprocess.run([sys.executable, os.path.join(os.path.dirname(os.path.abspath(__file__)), "make_corpus.py"), corpus],
                   check=True)
cases = json.load(open(os.path.join(corpus, "cases.json")))


# The limit is set by a shell that then execs ironkit (same pid, so wait4 still measures
# ironkit): preexec_fn is not safe with the worker threads below.
LIMITED = ["/bin/sh", "-c", 'ulimit -v %d && exec "$@"' % (AS_LIMIT // 1024), "sh"]


def run_case(c):
    """Runs one case; returns (problems, printed line, wall s, peak resident MB)."""
    args = [a.replace("{dir}", corpus) for a in c["args"]]
    t0 = time.time()
    with tempfile.TemporaryFile() as errf:
        p = subprocess.Popen(LIMITED + [binary] + args, stdout=subprocess.DEVNULL, stderr=errf,
                             stdin=subprocess.DEVNULL, env=dict(os.environ, DISPLAY=""))
        # wait4 on this pid gives this child's own peak resident memory (safe from several threads).
        while True:
            pid, status, usage = os.wait4(p.pid, os.WNOHANG)
            if pid:
                break
            if time.time() - t0 > WALL_LIMIT_S:
                p.kill()
                pid, status, usage = os.wait4(p.pid, 0)
                break
            time.sleep(0.01)
        p.returncode = os.waitstatus_to_exitcode(status)
        errf.seek(0)
        err = errf.read()
    wall = time.time() - t0
    rss_mb = usage.ru_maxrss / 1024.0
    rc = p.returncode
    problems = []
    if rc is None or rc < 0:
        problems.append("killed by signal %s" % (-rc if rc is not None else "?"))
    elif wall >= WALL_LIMIT_S:
        problems.append("timeout %.0f s" % wall)
    elif rc not in c["rc"]:
        problems.append("exit %d, expected %s" % (rc, c["rc"]))
    try:
        text = err.decode("utf-8")
    except UnicodeDecodeError:
        text = err.decode("utf-8", "replace")
        problems.append("stderr is not valid UTF-8")
    lines = [l for l in text.splitlines() if l.strip() and not l.startswith("[") and not l.startswith("warning:")]
    if rc not in (0, None) and rc > 0:
        # One line for errors and usage errors alike, "ironkit CMD: ...".
        if len(lines) != 1:
            problems.append("%d message lines" % len(lines))
        elif not lines[0].startswith("ironkit "):
            problems.append("the message does not start with 'ironkit COMMAND:'")
        if lines and any(ord(ch) < 0x20 for ch in lines[0]):
            problems.append("control bytes in the message")
        if c["file"] and lines and c["file"] not in lines[0] and os.path.basename(c["file"]) not in lines[0]:
            problems.append("message does not name %s" % os.path.basename(c["file"]))
    size_mb = (os.path.getsize(c["file"]) if c["file"] and os.path.isfile(c["file"]) else 0) / 2 ** 20
    bound = 2 * size_mb + ALLOWANCE_MB
    if rss_mb > bound:
        problems.append("peak memory %.0f MB > %.0f MB (2 x file + %d MB)" % (rss_mb, bound, ALLOWANCE_MB))
    elif "max_mb" in c and rss_mb > c["max_mb"]:  # the case's own ceiling, e.g. "no renderer loaded"
        problems.append("peak memory %.0f MB > the case's ceiling %d MB" % (rss_mb, c["max_mb"]))
    first = lines[0] if lines else ""
    line = "%-4s %-40s rc=%-3s %5.2fs %4.0fMB | %s" % ("FAIL" if problems else "ok", c["name"][:40], rc, wall, rss_mb,
                                                     first[:150])
    return problems, line, wall, rss_mb


selected = [c for c in cases if not only or any(o in c["name"] for o in only)]
# Cases are independent processes: run JOBS at a time (default 2; IRONKIT_CORPUS_JOBS), report in order.
with concurrent.futures.ThreadPoolExecutor(max(1, int(os.environ.get("IRONKIT_CORPUS_JOBS", 2)))) as pool:
    results = list(pool.map(run_case, selected))
failures = []
worst_wall = max([r[2] for r in results], default=0.0)
peak = max([r[3] for r in results], default=0.0)
for c, (problems, line, _, _) in zip(selected, results):
    print(line)
    if problems:
        failures.append((c["name"], problems))

print("peak resident memory of a case: %.0f MB (bound: 2 x file size + %d MB); slowest case %.2f s"
      % (peak, ALLOWANCE_MB, worst_wall))
for name, problems in failures:
    print("FAILED %s: %s" % (name, "; ".join(problems)))
print("%d cases, %d failed" % (len(selected), len(failures)))
sys.exit(1 if failures else 0)
