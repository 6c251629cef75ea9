#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Checks report.html as a user sees it: rendered by headless Chromium.

  check_report_html.py REPORT_HTML [--screenshot PNG] [--width PX]

Loads a copy of the report with a small probe script in headless Chromium
(Debian's `chromium`) and fails (exit 1) when
  - the page raised a JavaScript error or wrote to console.error,
  - a resource (a figure) failed to load,
  - an <img> did not decode (no natural width) or the page has none,
  - the number of decoded figures differs from the <img> tags of the file.
Prints one line per finding and a summary line (figures, tables, sections,
page height). --screenshot also writes the whole page as a PNG.
Exit 77 when no Chromium is installed (a test skips then).
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

SKIP = 77

# Runs before anything else of the page: collects errors and console.error.
PROBE_HEAD = """<script>
window.__aat = {errors: [], resources: []};
window.addEventListener('error', function (e) {
  if (e.target && e.target !== window && e.target.tagName) {
    window.__aat.resources.push(e.target.tagName + ' ' +
        String(e.target.src || e.target.href || '').slice(0, 80));
  } else {
    window.__aat.errors.push(String(e.message) + ' (line ' + e.lineno + ')');
  }
}, true);
var __aatConsoleError = console.error;
console.error = function () {
  window.__aat.errors.push('console.error: ' +
      Array.prototype.join.call(arguments, ' '));
  __aatConsoleError.apply(console, arguments);
};
</script>"""

# Runs when the page has loaded: writes what it found into the DOM.
PROBE_TAIL = """<script>
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.images);
  var out = document.createElement('pre');
  out.id = 'aat-check';
  out.style.display = 'none';
  out.textContent = 'AAT-CHECK ' + JSON.stringify({
    images: imgs.length,
    undecoded: imgs.filter(function (i) {
      return !i.complete || i.naturalWidth === 0; }).map(function (i, k) {
      return k; }),
    smallest: imgs.reduce(function (m, i) {
      return Math.min(m, i.naturalWidth, i.naturalHeight); }, 1e9),
    tables: document.querySelectorAll('table').length,
    sections: Array.prototype.map.call(document.querySelectorAll('h2'),
      function (h) { return h.textContent; }),
    height: Math.max(document.body.scrollHeight,
                     document.documentElement.scrollHeight),
    errors: window.__aat.errors,
    resources: window.__aat.resources}) + ' AAT-END';
  document.body.appendChild(out);
});
</script>"""


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def run_chromium(browser, url, extra, workdir):
    command = [browser, "--headless", "--no-sandbox", "--disable-gpu",
               "--disable-dev-shm-usage", "--hide-scrollbars",
               "--user-data-dir=" + os.path.join(workdir, "profile"),
               "--virtual-time-budget=20000"] + extra + [url]
    return subprocess.run(command, capture_output=True, text=True,
                          timeout=300)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("report_html")
    parser.add_argument("--screenshot")
    parser.add_argument("--width", type=int, default=1280)
    args = parser.parse_args()

    browser = chromium()
    if browser is None:
        print("check_report_html: no chromium installed, not checked")
        return SKIP
    with open(args.report_html, encoding="utf-8") as f:
        html = f.read()
    num_img_tags = len(re.findall(r"<img\b", html))
    head = html.find("<head>")
    if head >= 0:
        html = html[:head + 6] + PROBE_HEAD + html[head + 6:]
    else:
        html = PROBE_HEAD + html
    tail = html.rfind("</body>")
    html = (html[:tail] + PROBE_TAIL + html[tail:]) if tail >= 0 \
        else html + PROBE_TAIL

    with tempfile.TemporaryDirectory() as workdir:
        probed = os.path.join(workdir, "report.html")
        with open(probed, "w", encoding="utf-8") as f:
            f.write(html)
        url = "file://" + probed
        dump = run_chromium(browser, url, ["--dump-dom"], workdir)
        found = re.search(r'<pre id="aat-check"[^>]*>AAT-CHECK (.*?) AAT-END</pre>',
                          dump.stdout, re.S)
        if dump.returncode != 0 or not found:
            print("check_report_html: chromium did not render %s (exit %d): %s"
                  % (args.report_html, dump.returncode, dump.stderr[-2000:]))
            return 1
        check = json.loads(found.group(1).replace("&quot;", '"')
                           .replace("&amp;", "&").replace("&lt;", "<")
                           .replace("&gt;", ">"))
        problems = []
        problems += ["javascript: " + e for e in check["errors"]]
        problems += ["resource not loaded: " + r for r in check["resources"]]
        if check["undecoded"]:
            problems.append("figures that did not decode: %s of %d" % (
                check["undecoded"], check["images"]))
        if check["images"] == 0:
            problems.append("no figure at all")
        if check["images"] != num_img_tags:
            problems.append("%d figures rendered, the file has %d <img>"
                            % (check["images"], num_img_tags))
        if args.screenshot:
            height = min(max(int(check["height"]), 600), 30000)
            shot = run_chromium(
                browser, url,
                ["--screenshot=" + os.path.abspath(args.screenshot),
                 "--window-size=%d,%d" % (args.width, height)], workdir)
            if shot.returncode != 0 or not os.path.exists(args.screenshot):
                problems.append("no screenshot: " + shot.stderr[-500:])
    for p in problems:
        print("check_report_html: %s: %s" % (args.report_html, p))
    print("check_report_html: %s: %d figures (smallest side %d px), %d tables,"
          " %d sections, page %d px high, %d problems"
          % (args.report_html, check["images"],
             check["smallest"] if check["images"] else 0, check["tables"],
             len(check["sections"]), check["height"], len(problems)))
    print("check_report_html: sections: " + " | ".join(check["sections"]))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
