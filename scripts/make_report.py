#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Turns the report.json of `aat evaluate` into report.html: the seed paper's
tables 4-8 in its layout and plots made with matplotlib (Debian's
python3-matplotlib). Usage: make_report.py report.json report.html"""

import base64
import html
import io
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402


def png(fig):
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    return '<img src="data:image/png;base64,%s">' % base64.b64encode(
        buffer.getvalue()).decode("ascii")


def table(header, rows):
    out = ["<table><tr>"]
    out += ["<th>%s</th>" % html.escape(h) for h in header]
    out.append("</tr>")
    for row in rows:
        out.append("<tr>" + "".join("<td>%s</td>" % html.escape(str(c))
                                    for c in row) + "</tr>")
    out.append("</table>")
    return "".join(out)


def f(x, digits=3):
    return "-" if x is None else ("%.*f" % (digits, x))


def adjusted_key(report):
    """The adjusted column the plots show: ISO, else (a block whose only
    datum is its control points) AAT."""
    return "iso" if "iso" in report else "aat"


def icp_plot(report, title):
    fig, axes = plt.subplots(1, 2, figsize=(11, 5))
    for ax, key in zip(axes, ("dso", adjusted_key(report))):
        points = report[key]["check_points"]["points"]
        if not points:
            continue
        x = [p["known_m"][0] for p in points]
        y = [p["known_m"][1] for p in points]
        u = [p["error_m"][0] for p in points]
        v = [p["error_m"][1] for p in points]
        dz = [p["error_m"][2] for p in points]
        scale_m = max(1e-6, max(math.hypot(a, b) for a, b in zip(u, v)))
        for fp in report.get("footprints", []):
            ax.add_patch(Polygon(fp["corners_m"], closed=True, fill=False,
                                 lw=0.3, color="0.8"))
        sc = ax.scatter(x, y, c=dz, cmap="coolwarm", s=25,
                        vmin=-max(map(abs, dz)), vmax=max(map(abs, dz)))
        ax.quiver(x, y, u, v, angles="xy", scale_units="xy",
                  scale=scale_m / 400.0, width=0.004)
        ax.set_title("%s: planimetric error (longest %.3f m), colour: dZ [m]"
                     % (key.upper(), scale_m), fontsize=9)
        ax.set_aspect("equal")
        ax.set_xlabel("X (east) [m]")
        ax.set_ylabel("Y (north) [m]")
        fig.colorbar(sc, ax=ax, shrink=0.7)
    fig.suptitle(title)
    return png(fig)


def region_plot(report):
    grid = report[adjusted_key(report)]["residuals_by_region"]
    n = grid["grid"]
    fig, ax = plt.subplots(figsize=(5, 5))
    xs, ys, us, vs = [], [], [], []
    for r, row in enumerate(grid["rows_top_to_bottom"]):
        for c, cell in enumerate(row):
            xs.append(c + 0.5)
            ys.append(n - r - 0.5)
            us.append(cell["mean_vx_um"])
            vs.append(cell["mean_vy_um"])
            ax.text(c + 0.5, n - r - 0.85, str(cell["count"]), ha="center",
                    fontsize=7, color="0.4")
    longest = max([1e-9] + [math.hypot(a, b) for a, b in zip(us, vs)])
    ax.quiver(xs, ys, us, vs, angles="xy", scale_units="xy",
              scale=longest / 0.45)
    ax.set_xlim(0, n)
    ax.set_ylim(0, n)
    ax.set_xticks(range(n + 1))
    ax.set_yticks(range(n + 1))
    ax.grid(True)
    ax.set_aspect("equal")
    ax.set_title(adjusted_key(report).upper() +
                 " mean tie-point residual per image region\n"
                 "(longest %.2f um; counts in grey)" % longest, fontsize=9)
    return png(fig)


def parallax_plot(report):
    fig, ax = plt.subplots(figsize=(7, 4))
    for key, colour in (("dso", "tab:red"), (adjusted_key(report), "tab:blue")):
        values = [m["rms_y_parallax_um"] for m in
                  report[key]["stereo_models"]["models"]
                  if "rms_y_parallax_um" in m]
        if values:
            ax.hist(values, bins=30, alpha=0.6, color=colour,
                    label="%s (%d models)" % (key.upper(), len(values)))
    for t in report["dso"]["stereo_models"]["thresholds_um"]:
        ax.axvline(t, color="k", ls="--", lw=0.8)
    ax.set_xlabel("RMS y-parallax per model [um]")
    ax.set_ylabel("models")
    ax.legend()
    return png(fig)


def footprint_plot(report):
    fig, ax = plt.subplots(figsize=(7, 6))
    cmap = plt.get_cmap("tab20")
    for fp in report.get("footprints", []):
        ax.add_patch(Polygon(fp["corners_m"], closed=True, fill=False, lw=0.6,
                             color=cmap(fp["strip"] % 20)))
        ax.plot(fp["center_m"][0], fp["center_m"][1], ".", ms=2,
                color=cmap(fp["strip"] % 20))
    ax.autoscale()
    ax.set_aspect("equal")
    ax.set_title("Image footprints on the mean ground height, by strip",
                 fontsize=9)
    ax.set_xlabel("X (east) [m]")
    ax.set_ylabel("Y (north) [m]")
    return png(fig)

# Display units of the estimated calibration parameters (report.json gives
# them in SI units and mm): angles in mgon, interior orientation in um.
RAD_TO_MGON = 200000.0 / math.pi
DISPLAY_UNITS = {"rad": ("mgon", RAD_TO_MGON), "rad/s": ("mgon/s", RAD_TO_MGON),
                 "mm": ("um", 1000.0), "m": ("m", 1.0), "m/s": ("m/s", 1.0),
                 "s": ("s", 1.0), "": ("", 1.0)}
AXES = {"roll": 0, "pitch": 1, "yaw": 2, "x": 0, "y": 1, "z": 2}


def calibration_truth_of(name, truth):
    """The simulator's truth of an estimated parameter, in its display unit,
    or None: boresight, GNSS shift, time offset and dc/dx0/dy0 have one."""
    if not truth:
        return None
    base, _, camera = name.partition("[")
    camera = camera.rstrip("]")
    if base.startswith("boresight_"):
        return truth["boresight_rpy_mgon"][AXES[base[len("boresight_"):]]]
    if base.startswith("gnss_shift_"):
        return truth["gnss_shift_m"][AXES[base[len("gnss_shift_"):]]]
    if base == "time_offset":
        return truth.get("time_offset_s")
    if base in ("dc", "dx0", "dy0"):
        corrections = truth.get("interior_corrections_um", {})
        if not camera and len(corrections) == 1:
            camera = next(iter(corrections))
        if camera in corrections:
            return corrections[camera][("dc", "dx0", "dy0").index(base)]
    return None


def calibration_section(report, key):
    """The system calibration an adjustment estimated, with sigma, against
    the truth where the simulator left one; parameters held at their
    a-priori values say so instead of printing a sigma."""
    col = report[key]
    label = html.escape(col.get("label", key.upper()))
    estimates = col.get("calibration", [])
    parts = ["<h3>%s (calibration set %s)</h3>" % (
        label, html.escape(str(col.get("calibration_set", ""))))]
    if not estimates:
        parts.append("<p>No calibration parameter in this adjustment.</p>")
        return "".join(parts)
    truth = report.get("calibration_truth")
    rows = []
    for e in estimates:
        unit, scale = DISPLAY_UNITS.get(e["unit"], (e["unit"], 1.0))
        digits = 2 if unit in ("mgon", "um", "mgon/s") else 4
        value = e["value"] * scale
        t = calibration_truth_of(e["name"], truth)
        if e["estimated"]:
            sigma = e["sigma"] * scale
            normalised = "-" if t is None else f((value - t) / sigma, 2)
            sigma_text = f(sigma, digits)
        else:
            sigma_text, normalised = "not estimated", "-"
        rows.append([e["name"], unit, f(value, digits),
                     f(e["a_priori"] * scale, digits), sigma_text,
                     f(t, digits), normalised])
    header = ["parameter", "unit", "estimate", "a priori", "sigma"]
    if truth:
        header += ["truth", "(estimate - truth) / sigma"]
    else:
        rows = [r[:5] for r in rows]
    parts.append(table(header, rows))
    if not col.get("covariance_computed", True) or not any(
            e["estimated"] for e in estimates):
        parts.append("<p>No covariance: sigma and correlations not "
                     "computed.</p>")
    if col.get("degeneracies"):
        parts.append("<p><b>Not determinable:</b><br>" + "<br>".join(
            html.escape(d) for d in col["degeneracies"]) + "</p>")
    if col.get("calibration_decisions"):
        parts.append("<p>How the parameters were chosen:<br>" + "<br>".join(
            html.escape(d) for d in col["calibration_decisions"]) + "</p>")
    corr = col.get("calibration_correlation", {})
    if corr.get("names") and len(corr["names"]) > 1:
        parts.append(correlation_plot(corr, label))
    return "".join(parts)


def correlation_plot(corr, label):
    names, matrix = corr["names"], corr["matrix"]
    n = len(names)
    size = min(14.0, max(4.0, 0.35 * n + 2.0))
    fig, ax = plt.subplots(figsize=(size + 1.5, size))
    image = ax.imshow(matrix, cmap="RdBu_r", vmin=-1.0, vmax=1.0)
    ax.set_xticks(range(n))
    ax.set_yticks(range(n))
    ax.set_xticklabels(names, rotation=90, fontsize=7)
    ax.set_yticklabels(names, fontsize=7)
    # Every value of a small matrix, the strong ones of a large one.
    shown = 0.0 if n <= 12 else 0.5
    if n <= 30:
        for r in range(n):
            for c in range(n):
                if r != c and abs(matrix[r][c]) >= shown:
                    ax.text(c, r, "%.2f" % matrix[r][c], ha="center",
                            va="center", fontsize=6)
    fig.colorbar(image, ax=ax, shrink=0.7, label="correlation")
    ax.set_title("%s: correlations of the estimated calibration%s" % (
        html.unescape(label), "" if n <= 12 else " (|r| >= 0.5 printed)"),
        fontsize=9)
    return png(fig)


def tie_truth_section(report):
    """The tie measurements against the simulator's true pixels (rendered
    blocks only)."""
    t = report.get("tie_points_against_truth")
    if not t:
        return ""
    return ("<h2>Tie measurements against the simulator's truth</h2>"
            "<p>Each tie point's measurement in its first image cast onto the"
            " true terrain with the true orientation and camera, projected "
            "into the point's other images and compared with the measurement"
            " there.</p>" + table(
                ["images", "image pairs", "measurements compared",
                 "RMS [px] (within %g px)" % t["outlier_threshold_px"],
                 "median [px]", "outliers", "outlier share",
                 "true point outside the image"],
                [[t["images"], t["image_pairs"], t["measurements_compared"],
                  f(t["rms_px"], 3), f(t["median_px"], 3), t["outliers"],
                  "%.2f %%" % (100.0 * t["outlier_share"]),
                  t["outside_the_image"]]]))


def tie_point_section(report, key):
    """Tie-point quality of one adjustment (report.json "tie_points"): works
    on any block, no truth needed."""
    tp = report[key].get("tie_points")
    if not tp:
        return ""
    label = html.escape(report[key].get("label", key.upper()))
    parts = ["<h2>Tie-point quality: %s</h2>" % label]
    rays = sum(r * n for r, n in tp["rays_histogram"])
    parts.append("<p>%d tie points with 2 or more rays, %.2f rays per point "
                 "on average; median largest intersection angle %.1f deg.</p>"
                 % (tp["num_points"], rays / max(1, tp["num_points"]),
                    tp["median_angle_deg"]))
    for w in tp["warnings"]:
        parts.append("<p><b>Warning:</b> %s</p>" % html.escape(w))
    images = tp["images"]
    n = tp["grid"]
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    ax = axes[0]
    ax.bar([r for r, _ in tp["rays_histogram"]],
           [c for _, c in tp["rays_histogram"]], color="tab:blue")
    ax.set_xlabel("rays per point")
    ax.set_ylabel("points")
    ax.set_title("Rays per tie point", fontsize=9)
    ax = axes[1]
    edges = tp["angle_bin_edges_deg"]
    labels = ["<= %g" % edges[0]] + ["%g-%g" % (a, b) for a, b in
                                     zip(edges, edges[1:])] + \
        ["> %g" % edges[-1]]
    ax.bar(range(len(labels)), tp["angle_histogram"], color="tab:green")
    ax.set_xticks(range(len(labels)))
    ax.set_xticklabels(labels, rotation=45, fontsize=7)
    ax.set_xlabel("largest intersection angle [deg]")
    ax.set_ylabel("points")
    ax.set_title("Intersection angles", fontsize=9)
    ax = axes[2]
    totals = [[sum(img["points_per_region"][r * n + c] for img in images)
               for c in range(n)] for r in range(n)]
    image = ax.imshow(totals, cmap="viridis")
    for r in range(n):
        for c in range(n):
            ax.text(c, r, str(totals[r][c]), ha="center", va="center",
                    color="w", fontsize=8)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title("Tie-point observations per image region\n(all images, "
                 "top of the image up)", fontsize=9)
    fig.colorbar(image, ax=ax, shrink=0.7)
    parts.append(png(fig))
    parts.append(link_plot(report, tp, label))
    rows = []
    for img in images:
        rows.append([img["image"], img["strip"], img["num_points"],
                     "%d of %d" % (img["num_covered_regions"], n * n),
                     " ".join(str(c) for c in img["points_per_region"]),
                     f(img["residual_rms_um"], 2),
                     "weak" if img["weak"] else ""])
    parts.append("<details><summary>Per image (%d images, %d weak)</summary>"
                 % (len(images), sum(1 for i in images if i["weak"])) +
                 table(["image", "strip", "tie points", "regions covered",
                        "points per region (rows from the top)",
                        "residual RMS [um]", ""], rows) + "</details>")
    strip_rows = [[l["a"], l["b"], l["num_points"], "weak" if l["weak"]
                   else ""] for l in tp["strip_links"]]
    if strip_rows:
        parts.append(table(["strip", "strip", "shared tie points", ""],
                           strip_rows))
    return "".join(parts)


def link_plot(report, tp, label):
    """The image pairs that share tie points on the footprint map: line
    width by shared points, strip-to-strip links in orange, weak links red."""
    centers = {fp["image"]: fp["center_m"] for fp in report.get(
        "footprints", [])}
    fig, ax = plt.subplots(figsize=(7, 6))
    for fp in report.get("footprints", []):
        ax.add_patch(Polygon(fp["corners_m"], closed=True, fill=False,
                             lw=0.3, color="0.85"))
    most = max([1] + [l["num_points"] for l in tp["links"]])
    # Links between strips first, those in a strip and the weak ones on top.
    for link in sorted(tp["links"], key=lambda l: (l["same_strip"],
                                                    l["weak"])):
        a, b = centers.get(link["a"]), centers.get(link["b"])
        if a is None or b is None:
            continue
        colour = "red" if link["weak"] else (
            "tab:blue" if link["same_strip"] else "tab:orange")
        ax.plot([a[0], b[0]], [a[1], b[1]], color=colour,
                lw=0.3 + 3.0 * link["num_points"] / most,
                ls=":" if link["num_points"] == 0 else "-")
    weak = [img["image"] for img in tp["images"] if img["weak"]]
    for name in weak:
        if name in centers:
            ax.plot(centers[name][0], centers[name][1], "rx", ms=6)
    ax.autoscale()
    ax.set_aspect("equal")
    ax.set_title("%s: image pairs sharing tie points (width: count; blue in "
                 "a strip, orange between strips, red weak, x weak image)"
                 % html.unescape(label), fontsize=8)
    ax.set_xlabel("X (east) [m]")
    ax.set_ylabel("Y (north) [m]")
    return png(fig)


def main():
    report = json.load(open(sys.argv[1]))
    parts = ["<html><head><meta charset='utf-8'><title>aat report</title>",
             "<style>body{font-family:sans-serif;max-width:1150px;margin:auto}"
             "table{border-collapse:collapse;margin:8px 0}"
             "td,th{border:1px solid #999;padding:3px 8px;text-align:right}"
             "</style></head><body>",
             "<h1>Sensor orientation report</h1>",
             "<p>Project: %s<br>Calibration: %s<br>Images: %d, image sigma "
             "%.1f um</p>" % (html.escape(report["project"]),
                              html.escape(report["calibration_file"] or
                                          "(project)"),
                              report["num_images"], report["image_sigma_um"])]

    # Plausibility warnings of the adjustments (evaluation/plausibility.h)
    # come first: a report whose numbers look fine can still describe a
    # block that is not.
    warnings = report.get("plausibility_warnings", [])
    if warnings:
        parts.append("<h2>Warnings</h2>")
        parts.append("<table style='text-align:left'><tr><th>severity</th>"
                     "<th>code</th><th>adjustment</th><th>message</th></tr>" +
                     "".join("<tr><td>%s</td><td>%s</td><td>%s</td>"
                             "<td style='text-align:left'>%s</td></tr>" % (
                                 html.escape(w["severity"]),
                                 html.escape(w["code"]),
                                 html.escape(w.get("adjustment", "")),
                                 html.escape(w["message"]))
                             for w in warnings) + "</table>")

    used = report["calibration_used"]
    truth = report.get("calibration_truth")
    rows = []
    names = ["boresight roll [mgon]", "boresight pitch [mgon]",
             "boresight yaw [mgon]", "GNSS shift X [m]", "GNSS shift Y [m]",
             "GNSS shift Z [m]"]
    values = used["boresight_rpy_mgon"] + used["gnss_shift_m"]
    truths = (truth["boresight_rpy_mgon"] + truth["gnss_shift_m"]) if truth \
        else [None] * 6
    for name, value, t in zip(names, values, truths):
        rows.append([name, f(value, 4), f(t, 4),
                     f(None if t is None else value - t, 4)])
    for cam, corr in used["interior_corrections_um"].items():
        tcorr = (truth or {}).get("interior_corrections_um", {}).get(cam)
        for i, name in enumerate(("dc", "dx0", "dy0")):
            t = tcorr[i] if tcorr else None
            rows.append(["%s camera %s [um]" % (name, cam), f(corr[i], 2),
                         f(t, 2), f(None if t is None else corr[i] - t, 2)])
    parts.append("<h2>Calibration used for direct sensor orientation "
                 "(seed tables 4 and 5)</h2>")
    parts.append("<p>The calibration DSO applies to the GNSS/IMU "
                 "(%s); the adjustments estimate their own below.</p>" %
                 html.escape(report["calibration_file"] or
                             "the project's, zero where it gives none"))
    parts.append(table(["parameter", "used", "truth", "used - truth"], rows))
    parts.append("<h2>System calibration estimated by the adjustments</h2>")
    for key in ("iso", "aat"):
        if key in report:
            parts.append(calibration_section(report, key))

    dso = report["dso"]["check_points"]
    parts.append("<h2>Direct sensor orientation at ICPs (seed table 6)</h2>")
    if dso["num_points"] > 0:
        parts.append(table(
            ["ICPs", "sigma0 [um]", "RMS X [m]", "RMS Y [m]", "RMS Z [m]",
             "max |dX| [m]", "max |dY| [m]", "max |dZ| [m]"],
            [[dso["num_points"], f(dso["sigma0_um"], 1)] +
             [f(v) for v in dso["rms_m"]] + [f(v) for v in dso["max_abs_m"]]]))
    else:
        parts.append("<p>No check points in this block: no accuracy of direct"
                     " sensor orientation to state.</p>")

    parts.append("<h2>Stereo models (seed table 7)</h2>")
    rows = []
    for key in ("dso", adjusted_key(report)):
        m = report[key]["stereo_models"]
        cp = m["check_points"]
        shares = ["%.0f %%" % (100 * s) for s in m["share_above"]]
        rms = [f(v) for v in cp["rms_m"]] if cp["num_points"] > 0 \
            else ["no ICPs"] * 3
        rows.append([key.upper(), m["num_models"]] + rms +
                    [f(m["sigma0_rel_um"], 1)] + shares)
    thresholds = report["dso"]["stereo_models"]["thresholds_um"]
    parts.append(table(["orientation", "models", "RMS X [m]", "RMS Y [m]",
                        "RMS Z [m]", "sigma0,rel [um]"] +
                       ["> %g um" % t for t in thresholds], rows))

    # The integrated adjustments: ISO without GCPs (the seed's table 8) and,
    # where control points were used, AAT with them. Check points never
    # entered either; their accuracy is a forward intersection as for DSO.
    parts.append("<h2>Accuracy at check points: DSO, ISO, AAT "
                 "(seed tables 6 and 8)</h2>")
    parts.append("<p>Check points never enter an adjustment: every column "
                 "intersects them with its orientation held. Control used: "
                 "DSO none; ISO none (the seed's definition); AAT the GCPs "
                 "named in its label.</p>")
    rows = []
    if dso["num_points"] == 0:
        parts.append("<p>No check points in this project.</p>")
    else:
        rows.append(["DSO (no GCPs)", "-", dso["num_points"]] +
                    [f(v) for v in dso["rms_m"]] + ["-", "-", "-"])
    columns = [key for key in ("iso", "aat") if key in report]
    for key in columns:
        col = report[key]
        icp = col["check_points"]
        if icp["num_points"] == 0:
            continue
        rows.append([col.get("label", key.upper()), col["calibration_set"],
                     icp["num_points"]] + [f(v) for v in icp["rms_m"]] +
                    [f(v) for v in icp["predicted_rms_m"]])
    if rows:
        parts.append(table(
            ["orientation", "calibration set", "ICPs", "RMS X [m]",
             "RMS Y [m]", "RMS Z [m]", "predicted X [m]", "predicted Y [m]",
             "predicted Z [m]"], rows))
    rows = []
    for key in columns:
        col = report[key]
        groups = ", ".join("%s %s" % (g["group"], f(g["sigma0"], 2))
                           for g in col.get("groups", []) if g["sigma0"] > 0)
        rows.append([col.get("label", key.upper()), f(col.get("sigma0"), 3),
                     f(col["sigma0_um"], 2), f(col.get("tie_sigma_um"), 2) +
                     (" (estimated)" if col.get("tie_sigma_estimated")
                      else " (stated)"), groups])
    parts.append(table(["adjustment", "sigma0", "sigma0 [um]",
                        "tie sigma [um]", "sigma0 by group"], rows))
    for key in columns:
        if report[key].get("notes"):
            parts.append("<p><b>Note (%s):</b> " %
                         html.escape(report[key].get("label", key)) +
                         "<br>".join(html.escape(n)
                                     for n in report[key]["notes"]) + "</p>")
        if report[key]["warnings"]:
            parts.append("<p><b>Warnings (%s):</b><br>" %
                         html.escape(report[key].get("label", key)) +
                         "<br>".join(html.escape(w)
                                     for w in report[key]["warnings"]) +
                         "</p>")
    parts.append(tie_truth_section(report))
    for key in columns:
        parts.append(tie_point_section(report, key))
    parts.append("<h2>Plots</h2>")
    if any(report[key]["check_points"]["points"]
           for key in ("dso", adjusted_key(report))):
        parts.append(icp_plot(report, "Errors at independent check points"))
    else:
        parts.append("<p>Errors at independent check points: no check "
                     "points in this block.</p>")
    parts.append(region_plot(report))
    parts.append(parallax_plot(report))
    parts.append(footprint_plot(report))
    gpkg = os.path.join(os.path.dirname(os.path.abspath(sys.argv[2])),
                        "block.gpkg")
    if os.path.exists(gpkg):
        parts.append("<h2>GIS layers</h2><p><a href=\"block.gpkg\">block.gpkg"
                     "</a> beside this report (GeoPackage, project CRS; opens "
                     "in QGIS): footprints (EO, sigma, GNSS/IMU residuals, "
                     "tie-point counts), projection_centres, tie_points (rays,"
                     " sigma), control_points (GCPs and check points with "
                     "their residuals), residual_vectors (enlarged by their "
                     "<i>scale</i>); the field <i>adjustment</i> tells "
                     "dso, iso and aat apart.</p>")
    for key in columns:
        parts.append("<h2>Adjustment summary: %s</h2><pre>%s</pre>" % (
            html.escape(report[key].get("label", key)),
            html.escape(report[key]["summary"])))
    parts.append("</body></html>")
    tmp = sys.argv[2] + ".tmp"
    with open(tmp, "w") as out:
        out.write("\n".join(parts))
    os.replace(tmp, sys.argv[2])


if __name__ == "__main__":
    main()
