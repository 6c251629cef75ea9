#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""`mpirun -n 1/2/3 aat run` on one block against one process (issue 16 item 3).

Simulates a rendered-large block (--strips x --images-per-strip) and runs
`aat run` on it in these configurations, one after the other:

  1 process x 1 thread      aat run --threads 1
  2 processes x 1 thread    mpirun -n 2 aat run --threads 1, AAT_WORKER_THREADS=1
  1 process x 2 threads     aat run (the default; the reference)
  mpirun -n 1 / -n 2 / -n 3 with the default threads (-n 3: more ranks than
                            cores on a 2-core machine)

Printed per configuration: wall time, the extract and match stage times, the
items the workers did, what crossed rank 0's link, and whether the tie
points are byte-identical to the reference's (and the largest difference of
the adjusted orientation). Then the per-image and per-pair costs of one
core, and from them a projection of the distributed stages to a cluster of
--nodes nodes x --cores cores, with its assumptions.

  /usr/bin/python3 bench/mpi_bench.py [--aat build/pipeline/aat]
      [--strips 3 --images-per-strip 10] [--out DIR --keep]
      [--project-images 10000 --nodes 16 --cores 32]
"""

import argparse
import csv
import os
import re
import shutil
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from scaling_bench import PAIRS, STAGE, run  # noqa: E402

WORKERS = re.compile(r"^(extract|match): .*; (\d+) on the workers")
LINK = re.compile(r"^mpi: (\d+) ranks; rank 0 sent ([0-9.]+) MB in (\d+) "
                  r"messages, received ([0-9.]+) MB")
KEYPOINTS = re.compile(r"^extract: \d+ images extracted \((\d+) keypoints")
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}


def read_orientation(path):
    rows = {}
    with open(path) as f:
        for r in csv.reader(f):
            if not r or r[0].startswith("#") or r[0] == "image":
                continue
            rows[r[0]] = [float(x) for x in r[1:7]]
    return rows


def compare(reference, out):
    same = all(
        open(os.path.join(reference, "workspace", f), "rb").read() ==
        open(os.path.join(out, "workspace", f), "rb").read()
        for f in ("tiepoints_image.csv", "tiepoints_object.csv"))
    a = read_orientation(os.path.join(reference, "adjustment",
                                      "orientation.csv"))
    b = read_orientation(os.path.join(out, "adjustment", "orientation.csv"))
    worst = max(abs(x - y) for k in a for x, y in zip(a[k], b[k]))
    return same, worst


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--aat", default="build/pipeline/aat")
    p.add_argument("--mpirun", default="mpirun")
    p.add_argument("--strips", type=int, default=3)
    p.add_argument("--images-per-strip", type=int, default=10)
    p.add_argument("--out")
    p.add_argument("--keep", action="store_true")
    p.add_argument("--project-images", type=int, default=10000)
    p.add_argument("--nodes", type=int, default=16)
    p.add_argument("--cores", type=int, default=32)
    p.add_argument("--link-gbit", type=float, default=10.0)
    args = p.parse_args()
    aat = os.path.abspath(args.aat)
    out = args.out or tempfile.mkdtemp(prefix="aat_mpi_bench_")
    os.makedirs(out, exist_ok=True)
    sim = os.path.join(out, "sim")
    shutil.rmtree(sim, ignore_errors=True)
    run([aat, "simulate", "--preset", "rendered-large", "--strips",
         str(args.strips), "--images-per-strip", str(args.images_per_strip),
         "--out", sim], os.path.join(out, "simulate.log"))
    project = os.path.join(sim, "rendered-large", "project.yaml")
    # --bind-to none: Open MPI binds each rank to one core when there are
    # at most two ranks, which would leave rank 0 one core for its threads.
    mpirun = [args.mpirun, "--oversubscribe", "--bind-to", "none", "-n"]
    configs = [
        ("1 process x 1 thread", [aat], ["--threads", "1"], {}),
        ("mpirun -n 2, 1 thread each", mpirun + ["2", aat], ["--threads", "1"],
         dict(MPI_ENV, AAT_WORKER_THREADS="1")),
        ("1 process x 2 threads", [aat], [], {}),
        ("mpirun -n 1", mpirun + ["1", aat], [], MPI_ENV),
        ("mpirun -n 2", mpirun + ["2", aat], [], MPI_ENV),
        ("mpirun -n 3", mpirun + ["3", aat], [], MPI_ENV),
    ]
    rows = []
    reference = None
    for k, (name, launcher, flags, env) in enumerate(configs):
        run_dir = os.path.join(out, "run%d" % k)
        shutil.rmtree(run_dir, ignore_errors=True)
        wall, _, text = run(
            launcher + ["run", project, "--out", run_dir] + flags,
            os.path.join(out, "run%d.log" % k), env)
        row = {"config": name, "wall_s": wall, "extract_s": 0.0,
               "match_s": 0.0, "extract_remote": 0, "match_remote": 0,
               "sent_mb": 0.0, "received_mb": 0.0, "dir": run_dir}
        for line in text.splitlines():
            m = STAGE.match(line)
            if m and m.group(1) in ("extract", "match"):
                row[m.group(1) + "_s"] = float(m.group(2))
            m = WORKERS.match(line)
            if m:
                row[m.group(1) + "_remote"] += int(m.group(2))
            m = PAIRS.match(line)
            if m:
                row["pairs"] = int(m.group(1))
            m = KEYPOINTS.match(line)
            if m:
                row["keypoints"] = int(m.group(1))
            m = LINK.match(line)
            if m:
                row["sent_mb"] = float(m.group(2))
                row["received_mb"] = float(m.group(4))
        rows.append(row)
        if name == "1 process x 2 threads":
            reference = run_dir
        print("%-28s %7.1f s  (extract %.1f s, match %.1f s)" %
              (name, wall, row["extract_s"], row["match_s"]), flush=True)
    images = args.strips * args.images_per_strip
    print("\nblock: %d images, %d pairs; %s" %
          (images, rows[0].get("pairs", 0), os.cpu_count() and
           "%d cores" % os.cpu_count()))
    print("| configuration | wall s | extract s | match s | on the workers "
          "(images / pairs) | rank 0 sent / received MB | tie points as the "
          "reference | max orientation difference |")
    print("|---|---|---|---|---|---|---|---|")
    for row in rows:
        same, worst = compare(reference, row["dir"])
        print("| %s | %.1f | %.1f | %.1f | %d / %d | %.1f / %.1f | %s | %.1e |"
              % (row["config"], row["wall_s"], row["extract_s"],
                 row["match_s"], row["extract_remote"], row["match_remote"],
                 row["sent_mb"], row["received_mb"],
                 "identical" if same else "DIFFERENT", worst))
    # Costs of one core (the one-thread run) and the projection.
    one = rows[0]
    pairs = one.get("pairs", 1)
    per_image = one["extract_s"] / images
    per_pair = one["match_s"] / pairs
    pairs_per_image = pairs / images
    ref = next(r for r in rows if r["dir"] == reference)
    serial_per_image = (ref["wall_s"] - ref["extract_s"] -
                        ref["match_s"]) / images
    # What crossed rank 0's link in the -n 3 run: an image's features
    # (keypoints of 20 bytes, descriptors of 128) to the workers, the
    # extracted features and the pairs' results back.
    n3 = rows[-1]
    workers = 2
    image_mb = one.get("keypoints", 8000) * 148 / 1e6
    sends = n3["sent_mb"] / (image_mb * images * workers)
    result_mb = max(0.0, n3["received_mb"] - n3["extract_remote"] *
                    image_mb) / max(1, n3["match_remote"])
    total_cores = args.nodes * args.cores
    n = args.project_images
    compute_s = (n * per_image + n * pairs_per_image * per_pair) / total_cores
    link_gb = (n * (args.nodes - 1) * sends * image_mb +
               n * image_mb + n * pairs_per_image * result_mb) / 1000.0
    link_s = link_gb * 8.0 / args.link_gbit
    print("\nper core: %.3f s per image (extract), %.3f s per pair (match); "
          "%.1f pairs per image; the other stages on rank 0: %.2f s per "
          "image at 2 threads" % (per_image, per_pair, pairs_per_image,
                                  serial_per_image))
    print("rank 0's link (-n 3): each image sent %.2f times to each worker "
          "(%.2f MB of features), %.3f MB back per pair" %
          (sends, image_mb, result_mb))
    print("projection, %d images on %d nodes x %d cores:" %
          (n, args.nodes, args.cores))
    print("  extract + match: %.0f s of compute spread over %d cores; "
          "rank 0's link carries %.0f GB: %.0f s at %.0f Gbit/s" %
          (compute_s, total_cores, link_gb, link_s, args.link_gbit))
    print("  the rest on rank 0 (tracks, adjustments, evaluation) at this "
          "machine's per-image cost: %.0f s" % (serial_per_image * n))
    if not args.keep and not args.out:
        shutil.rmtree(out, ignore_errors=True)


if __name__ == "__main__":
    main()
