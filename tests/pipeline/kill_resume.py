#!/usr/bin/python3
"""Kills `objrecon run` with SIGKILL at random points, checks that every file it left is complete,
finishes the folder with `objrecon run --resume`, and compares the result with an uninterrupted
run: every file byte for byte, except the timing fields of the JSON files (TIMING below).

usage: kill_resume.py OBJRECON WORKDIR [--kills N] [--seed S] [--frames F]
"""
import argparse
import json
import os
import random
import shutil
import signal
import struct
import subprocess
import sys
import time

# The only fields allowed to differ between a resumed and an uninterrupted run.
TIMING = {"frame": ("stage_ms",), "summary": ("stage_ms", "fps_compute", "fps_end_to_end", "wall_s")}
RUN_ARGS = ["--threads", "1"]


def is_temp(name):
    return name.startswith(".") and ".tmp." in name


def listing(d):
    """Visible (non-temporary) files and the temporaries, both sorted."""
    names = sorted(os.listdir(d)) if os.path.isdir(d) else []
    return [n for n in names if not is_temp(n)], [n for n in names if is_temp(n)]


def check_complete(path):
    """Raises AssertionError unless `path` is a whole file of its kind."""
    data = open(path, "rb").read()
    name = os.path.basename(path)
    if name.endswith(".json"):
        json.loads(data)
    elif name.endswith(".ply"):
        end = data.find(b"end_header\n")
        assert data.startswith(b"ply\n") and end > 0, f"{path}: no PLY header"
        header = data[:end].decode()
        count = int(header.split("element vertex ")[1].split("\n")[0])
        assert len(data) == end + len(b"end_header\n") + 23 * count, f"{path}: {len(data)} bytes for {count} vertices"
    elif name.endswith(".png"):
        assert data.startswith(b"\x89PNG\r\n\x1a\n"), f"{path}: no PNG signature"
        assert data[-12:] == struct.pack(">I", 0) + b"IEND" + bytes.fromhex("ae426082"), f"{path}: no IEND chunk"
    else:
        raise AssertionError(f"{path}: unexpected file")


def comparable(path):
    """The bytes of a file, or for JSON the document without its timing fields."""
    data = open(path, "rb").read()
    name = os.path.basename(path)
    if not name.endswith(".json") or name == "run.json":
        return data
    doc = json.loads(data)
    for key in TIMING["summary" if name == "summary.json" else "frame"]:
        assert key in doc, f"{path}: no {key}"
        del doc[key]
    return doc


def run(objrecon, scene, out, *extra):
    return subprocess.run([objrecon, "run", "--input", scene, "--out", out, *RUN_ARGS, *extra],
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def killed_run(objrecon, scene, out, files_before_kill, delay_s):
    """Starts a run, waits until `files_before_kill` output files exist (or it ends), waits
    `delay_s` more and sends SIGKILL. Returns True when the process was still running."""
    p = subprocess.Popen([objrecon, "run", "--input", scene, "--out", out, *RUN_ARGS],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    while p.poll() is None and len(listing(out)[0]) < files_before_kill:
        time.sleep(0.001)
    time.sleep(delay_s)
    alive = p.poll() is None
    p.send_signal(signal.SIGKILL)
    p.wait()
    return alive


def fail(msg):
    print("FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("objrecon")
    ap.add_argument("work")
    ap.add_argument("--kills", type=int, default=20)
    ap.add_argument("--seed", type=int, default=10)
    ap.add_argument("--frames", type=int, default=8)
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    scene = os.path.join(a.work, "scene")
    r = subprocess.run([a.objrecon, "synth", "--out", scene, "--frames", str(a.frames), "--seed", "3",
                        "--sensor", "xtion"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        fail("synth: " + r.stderr)
    ref = os.path.join(a.work, "ref")
    t0 = time.monotonic()
    r = run(a.objrecon, scene, ref)
    ref_s = time.monotonic() - t0
    if r.returncode != 0:
        fail("reference run: " + r.stderr)
    ref_files, ref_tmp = listing(ref)
    if ref_tmp or "summary.json" not in ref_files or "run.json" not in ref_files:
        fail(f"reference run left {ref_files} {ref_tmp}")
    expected = {n: comparable(os.path.join(ref, n)) for n in ref_files}

    rng = random.Random(a.seed)
    mid_run = redone_total = kept_total = 0
    for i in range(a.kills):
        out = os.path.join(a.work, f"kill{i:02d}")
        k = rng.randint(0, len(ref_files) - 1)  # kill once k files are there (the last is summary.json)
        delay = rng.uniform(0.0, 0.05)
        alive = killed_run(a.objrecon, scene, out, k, delay)
        mid_run += alive
        visible, temps = listing(out)
        for n in visible:
            try:
                check_complete(os.path.join(out, n))
            except (AssertionError, ValueError) as e:
                fail(f"kill {i} (after {k} files + {delay * 1000:.0f} ms): half-written file: {e}")
        stems = {n[: -len(".json")] for n in visible if n.endswith(".json") and n not in ("run.json", "summary.json")}
        before = {n: os.stat(os.path.join(out, n)).st_mtime_ns for n in visible
                  if n.split("-")[0].split(".")[0] in stems}
        r = run(a.objrecon, scene, out, "--resume")
        if r.returncode != 0:
            fail(f"kill {i}: resume failed: {r.stderr.strip()}")
        got_files, got_tmp = listing(out)
        if got_files != ref_files or got_tmp:
            fail(f"kill {i}: resumed folder has {got_files} + {got_tmp}, expected {ref_files}")
        for n in ref_files:
            if comparable(os.path.join(out, n)) != expected[n]:
                fail(f"kill {i}: {n} differs from the uninterrupted run (beyond timings)")
        for n, mt in before.items():  # frames complete at the kill were not redone
            if os.stat(os.path.join(out, n)).st_mtime_ns != mt:
                fail(f"kill {i}: {n} was complete but was rewritten by --resume")
        kept_total += len(stems)
        redone_total += a.frames - len(stems)
        print(f"kill {i:2d}: after {k:2d} files + {delay * 1000:4.1f} ms, {'mid-run' if alive else 'after the end'}: "
              f"{len(visible)} files, {len(temps)} temporaries left; resume kept {len(stems)} frames, "
              f"redid {a.frames - len(stems)}; identical apart from timings")
        shutil.rmtree(out)
    if mid_run < a.kills // 2:
        fail(f"only {mid_run} of {a.kills} kills hit a running process")

    # Refusals: other options, other input, a foreign folder. Nothing in them may change.
    def refused(out, expect, *extra):
        snapshot = {n: open(os.path.join(out, n), "rb").read() for n in listing(out)[0]}
        r = run(a.objrecon, scene, out, "--resume", *extra)
        lines = r.stderr.strip().splitlines()
        if r.returncode != 1 or not lines or expect not in lines[-1] or not lines[-1].startswith("error: "):
            fail(f"resume {extra}: expected exit 1 and an error naming {expect}, got {r.returncode}: {r.stderr}")
        if {n: open(os.path.join(out, n), "rb").read() for n in listing(out)[0]} != snapshot:
            fail(f"refused resume {extra} changed {out}")
        print(f"refused: {lines[-1]}")

    refused(ref, "bcc_lambda", "--lambda=3")
    mutated = os.path.join(a.work, "scene-mutated")
    shutil.copytree(scene, mutated)
    out = os.path.join(a.work, "mutated")
    if run(a.objrecon, mutated, out).returncode != 0:
        fail("run on the copy")
    with open(os.path.join(mutated, "synth.json"), "a") as f:
        f.write(" ")
    r = subprocess.run([a.objrecon, "run", "--input", mutated, "--out", out, *RUN_ARGS, "--resume"],
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if r.returncode != 1 or "input_digest" not in r.stderr:
        fail(f"resume over a changed input: expected a refusal naming input_digest, got {r.returncode}: {r.stderr}")
    print("refused: " + r.stderr.strip().splitlines()[-1])
    foreign = os.path.join(a.work, "foreign")
    os.makedirs(foreign)
    open(os.path.join(foreign, "notes.txt"), "w").write("mine\n")
    refused(foreign, "no run.json")
    print(f"OK: {a.kills} kills ({mid_run} mid-run), {kept_total} frames kept and {redone_total} redone by --resume, "
          f"all identical to the uninterrupted run apart from timings (reference run {ref_s:.1f} s)")


if __name__ == "__main__":
    main()
