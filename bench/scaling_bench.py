#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""How the cost of `aat run` grows with the block (issue 16 item 1).

For each block size N, `aat simulate --preset rendered-large` renders a block
of S strips x M images (S = round(sqrt(N / 2)), M = round(N / S); 1000 x 750
px, ground sampling 0.12 m, 70 % / 40 % overlap), then `aat run` orients it
with its defaults under GNU time. Printed per size, and written to
OUT/scaling.csv: the wall time of each stage (from the run's "stage NAME:
T s" lines), time per image and per pair, pairs per image, the peak memory
(maximum resident set size) and the outcome (images oriented, tie points,
ICP RMS of the ISO and AAT columns, from summary.yaml).

  /usr/bin/python3 bench/scaling_bench.py [--aat build/pipeline/aat]
                         [--sizes 50,200,500]
                         [--out DIR] [--plot PNG] [--keep]

--out: working folder (default a folder under /tmp, removed unless --keep).
--plot: a figure of per-stage time and peak memory against the block size
(matplotlib).
"""

import argparse
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

STAGE = re.compile(r"^stage (\S+): ([0-9.]+) s")
PAIRS = re.compile(r"^pairs: pairs: (\d+) of (\d+)")
VERIFIED = re.compile(r"^match: (\d+) pairs: (\d+) verified")
RSS = re.compile(r"Maximum resident set size \(kbytes\): (\d+)")


def shape_of(n):
    strips = max(1, round(math.sqrt(n / 2.0)))
    return strips, max(2, round(n / strips))


def run(cmd, log_path, env=None):
    """Runs cmd under GNU time (with `env` added to the environment);
    returns (seconds, peak MiB, output)."""
    full_env = dict(os.environ)
    full_env.update(env or {})
    start = time.monotonic()
    with open(log_path, "w") as log:
        proc = subprocess.run(["/usr/bin/time", "-v"] + cmd, stdout=log,
                              stderr=subprocess.STDOUT, text=True,
                              env=full_env)
    seconds = time.monotonic() - start
    with open(log_path) as log:
        text = log.read()
    if proc.returncode != 0:
        sys.exit("failed (exit %d): %s\nsee %s" %
                 (proc.returncode, " ".join(cmd), log_path))
    rss = RSS.findall(text)
    return seconds, (int(rss[-1]) / 1024.0 if rss else float("nan")), text


def measure(aat, n, out):
    strips, per_strip = shape_of(n)
    sim = os.path.join(out, "sim%d" % n)
    shutil.rmtree(sim, ignore_errors=True)
    sim_s, _, _ = run([aat, "simulate", "--preset", "rendered-large",
                       "--strips", str(strips), "--images-per-strip",
                       str(per_strip), "--out", sim],
                      os.path.join(out, "simulate%d.log" % n))
    project = os.path.join(sim, "rendered-large", "project.yaml")
    run_dir = os.path.join(out, "run%d" % n)
    shutil.rmtree(run_dir, ignore_errors=True)
    wall_s, peak_mib, text = run(
        [aat, "run", project, "--out", run_dir],
        os.path.join(out, "run%d.log" % n))
    row = {"images": strips * per_strip, "strips": strips,
           "images_per_strip": per_strip, "simulate_s": round(sim_s, 1),
           "wall_s": round(wall_s, 1), "peak_mib": round(peak_mib)}
    for line in text.splitlines():
        m = STAGE.match(line)
        if m:
            row["stage_" + m.group(1)] = float(m.group(2))
        m = PAIRS.match(line)
        if m:
            row["pairs"] = int(m.group(1))
        m = VERIFIED.match(line)
        if m:
            row["verified_pairs"] = int(m.group(2))
    row.update(read_summary(os.path.join(run_dir, "summary.yaml")))
    return row


def read_summary(path):
    """Headline figures of summary.yaml (its flat "key: value" lines)."""
    out = {}
    with open(path) as f:
        for line in f:
            key, _, value = line.partition(":")
            if key in ("num_oriented_images", "num_tie_points"):
                out[key] = int(value)
            elif key in ("iso_icp_rms_m", "aat_icp_rms_m"):
                out[key] = [float(v) for v in value.strip(" []\n").split(",")]
    return out


def print_table(rows, stages):
    head = ["images", "oriented", "tie points", "pairs", "pairs/img"] + [
        s + " s" for s in stages] + [
        "total s", "s/img", "ms/pair (match)", "peak MiB", "ISO ICP RMS m",
        "AAT ICP RMS m"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for r in rows:
        n = r["images"]
        pairs = r.get("pairs", 0)
        cells = [str(n), str(r.get("num_oriented_images", "?")),
                 str(r.get("num_tie_points", "?")), str(pairs),
                 "%.1f" % (pairs / n)]
        cells += ["%.1f" % r.get("stage_" + s, 0.0) for s in stages]
        match_ms = (1000.0 * r.get("stage_match", 0.0) / pairs
                    if pairs else float("nan"))
        cells += ["%.1f" % r["wall_s"], "%.3f" % (r["wall_s"] / n),
                  "%.1f" % match_ms, str(r["peak_mib"])]
        for key in ("iso_icp_rms_m", "aat_icp_rms_m"):
            cells.append("/".join("%.3f" % v for v in r[key])
                         if key in r else "-")
        print("| " + " | ".join(cells) + " |")


def plot(rows, stages, path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("no plot: matplotlib is not installed (Debian python3-matplotlib)")
        return
    n = [r["images"] for r in rows]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for s in stages:
        ax1.plot(n, [r.get("stage_" + s, 0.0) / r["images"] for r in rows],
                 marker="o", label=s)
    ax1.plot(n, [r["wall_s"] / r["images"] for r in rows], "k--", marker="s",
             label="total")
    ax1.set_xlabel("images")
    ax1.set_ylabel("seconds per image")
    ax1.set_xscale("log")
    ax1.legend(fontsize=8)
    ax1.grid(True, alpha=0.3)
    ax2.plot(n, [r["peak_mib"] for r in rows], marker="o")
    ax2.set_xlabel("images")
    ax2.set_ylabel("peak memory, MiB")
    ax2.set_xscale("log")
    ax2.grid(True, alpha=0.3)
    fig.suptitle("aat run on rendered-large blocks (%d cores)" %
                 os.cpu_count())
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    print("plot: " + path)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--aat", default="build/pipeline/aat")
    parser.add_argument("--sizes", default="50,200,500")
    parser.add_argument("--out")
    parser.add_argument("--plot")
    parser.add_argument("--keep", action="store_true")
    args = parser.parse_args()
    if not shutil.which("/usr/bin/time"):
        sys.exit("needs GNU time (/usr/bin/time; Debian package time)")
    aat = os.path.abspath(args.aat)
    out = args.out or tempfile.mkdtemp(prefix="aat_scaling_")
    os.makedirs(out, exist_ok=True)
    print("cores: %d; load average at start: %s" %
          (os.cpu_count(), open("/proc/loadavg").read().strip()))
    rows = []
    for n in [int(s) for s in args.sizes.split(",")]:
        row = measure(aat, n, out)
        rows.append(row)
        print("size %d done: %s" % (n, json.dumps(row)), flush=True)
    stages = []
    for r in rows:
        for key in r:
            if key.startswith("stage_") and key[6:] not in stages:
                stages.append(key[6:])
    print_table(rows, stages)
    keys = sorted({k for r in rows for k in r})
    with open(os.path.join(out, "scaling.csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=keys)
        writer.writeheader()
        for r in rows:
            writer.writerow({k: json.dumps(v) if isinstance(v, list) else v
                             for k, v in r.items()})
    if args.plot:
        plot(rows, stages, args.plot)
    print("load average at end: " + open("/proc/loadavg").read().strip())
    if not args.keep and not args.out:
        shutil.rmtree(out, ignore_errors=True)


if __name__ == "__main__":
    main()
