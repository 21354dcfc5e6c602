#!/usr/bin/python3
"""The trainer's dashboard and the 3D view in a real browser (headless Chromium).

Starts vr_server --http, eval_logger, a simulated trainer and student on haptic_node
(drilling) and trainer_console --http on loopback DDS, then loads each page and checks what
a person would: the users are listed, the plots update, the 3D view has the meshes and the
tool moves, a strategy switch from the page reaches the student's node (its record), a cue
button reaches the student, a command without the token is refused, the feedback picture of
a finished trial is shown. Every page gets a screenshot; any browser console error fails.

With --bench-json FILE it also measures web.sample_to_browser_ms.{p50,p95},
web.page_load_ms, web.console_cpu_percent and web.vr_view_fps and writes them as JSON.

Exit codes: 0 passed, 1 a check failed, 2 usage, 77 Chromium / chromedriver / selenium
missing (the test is skipped with one line, never passed).
"""
import argparse
import csv
import json
import os
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

SKIP = 77


def fail(msg):
    print(f"web_check: FAILED: {msg}", file=sys.stderr)
    raise SystemExit(1)


def wait_for(what, pred, timeout=20.0, period=0.1):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        v = pred()
        if v:
            return v
        time.sleep(period)
    fail(f"{what} (waited {timeout:.0f} s)")


class Session:
    """The processes of one training session on loopback DDS."""

    def __init__(self, build, out, dds, domain, duration):
        self.out, self.procs, self.build = out, [], build
        net = ["--dds", dds, "--domain", str(domain)]
        # The trainer's node on the other vendor: a mixed deployment, shown in the DDS column.
        self.vendors = {"student": dds,
                        "trainer": "fastdds" if dds == "cyclonedds" else "cyclonedds"}
        nodes = os.path.join(build, "nodes")
        self.feedback = os.path.join(out, "feedback")
        os.makedirs(self.feedback, exist_ok=True)
        self.vr = self.spawn("vr_server", [f"{nodes}/vr_server/vr_server", *net, "--http", "0",
                                           "--url-file", f"{out}/vr.url", "--quiet"])
        self.logger = self.spawn("eval_logger", [f"{nodes}/eval_logger/eval_logger", "run", "--db",
                                                 f"{out}/session.db", *net, "--feedback",
                                                 self.feedback, "--quiet"])
        time.sleep(1.0)  # the BVH build
        vr_url = wait_for("vr_server printed its URL", lambda: self.read(f"{out}/vr.url"))
        node = [f"{nodes}/haptic_node/haptic_node", "--scene", "drilling", "--domain",
                str(domain), "--session", "--sound", "off", "--strategy", "control", "--duration",
                str(duration), "--quiet"]
        self.spawn("trainer", node + ["--dds", self.vendors["trainer"], "--user", "trainer", "--role", "trainer", "--peer",
                                      "student", "--operator", "trainer:seed=3", "--record",
                                      f"{out}/trainer.csv", "--stats-json", f"{out}/trainer.json"])
        self.spawn("student", node + ["--dds", self.vendors["student"], "--user", "student", "--role", "student", "--peer",
                                      "trainer", "--operator", "student:bias=-8,seed=5",
                                      "--record", f"{out}/student.csv", "--stats-json",
                                      f"{out}/student.json"])
        self.console = self.spawn("trainer_console",
                                  [f"{nodes}/trainer_console/trainer_console", "--http", "0",
                                   "--url-file", f"{out}/console.url", "--feedback",
                                   self.feedback, "--vr-url", vr_url.strip(), *net])
        self.vr_url = vr_url.strip()
        self.console_url = wait_for("trainer_console printed its URL",
                                    lambda: self.read(f"{out}/console.url")).strip()

    @staticmethod
    def read(path):
        try:
            with open(path) as f:
                return f.read()
        except OSError:
            return ""

    def spawn(self, name, argv):
        log = open(os.path.join(self.out, f"{name}.log"), "w")
        p = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT)
        self.procs.append((name, p))
        return p

    def stop_nodes(self, timeout):
        """SIGTERM to both haptic nodes (they write their records and stats and exit 0)."""
        for name, p in self.procs:
            if name in ("trainer", "student") and p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for name, p in self.procs:
            if name in ("trainer", "student"):
                try:
                    p.wait(timeout=timeout)
                except subprocess.TimeoutExpired:
                    fail(f"{name} did not end within {timeout} s")
                if p.returncode != 0:
                    fail(f"{name} exited with {p.returncode}: {self.read(self.out + '/' + name + '.log')}")

    def stop(self):
        for name, p in self.procs:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for name, p in self.procs:
            try:
                p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                p.kill()


def browser(shots):
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        print("web_check: SKIPPED: python3-selenium is not installed (launch-scripts/setup)")
        raise SystemExit(SKIP)
    chromium = shutil.which("chromium")
    driver_bin = shutil.which("chromedriver")
    if not chromium or not driver_bin:
        print("web_check: SKIPPED: chromium or chromedriver missing (launch-scripts/setup)")
        raise SystemExit(SKIP)
    o = webdriver.ChromeOptions()
    o.binary_location = chromium
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage",
              "--enable-unsafe-swiftshader", "--disable-accelerated-2d-canvas",
              "--window-size=1400,1100"):
        o.add_argument(a)
    o.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    try:
        return webdriver.Chrome(service=Service(driver_bin), options=o)
    except Exception as e:  # Chromium cannot start here: skip with one line
        print(f"web_check: SKIPPED: Chromium does not start: {str(e).splitlines()[0]}")
        raise SystemExit(SKIP)


def console_errors(d, page):
    bad = [e for e in d.get_log("browser") if e.get("level") == "SEVERE"]
    if bad:
        fail(f"browser console errors on {page}: {bad}")


def post(url, body, token=None, timeout=5):
    base = url.split("?")[0]
    q = f"?token={token}" if token else ""
    req = urllib.request.Request(base + "api/command" + q, data=body.encode(), method="POST")
    try:
        with urllib.request.urlopen(req, timeout=timeout) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read() or b"{}")


def state(url):
    """GET /api/state with the token of the page's URL (the API refuses without it)."""
    base, _, query = url.partition("?")
    with urllib.request.urlopen(base + "api/state?" + query, timeout=5) as r:
        return json.loads(r.read())


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def cpu_seconds(pid):
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def percentile(xs, p):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(p / 100 * (len(xs) - 1))))]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", required=True, help="the build directory")
    ap.add_argument("--out", help="where logs, records and screenshots go (default: a temp dir)")
    ap.add_argument("--shots", help="also copy the screenshots here (the README's pictures)")
    ap.add_argument("--dds", default="cyclonedds", choices=["cyclonedds", "fastdds"])
    ap.add_argument("--domain", type=int, default=150 + os.getpid() % 50)
    ap.add_argument("--bench-json", help="measure the web.* figures and write them here")
    a = ap.parse_args()
    if not os.path.isdir(a.build):
        print(f"web_check: --build: no such directory '{a.build}'", file=sys.stderr)
        return 2
    out = a.out or tempfile.mkdtemp(prefix="hvt_web_check.")
    os.makedirs(out, exist_ok=True)
    d = browser(out)
    bench = {}
    s = Session(a.build, out, a.dds, a.domain, duration=120)  # stopped when the checks end
    print(f"web_check: session on domain {a.domain}, files in {out}")
    try:
        # --- The dashboard ----------------------------------------------------------------
        t_nav = time.monotonic()
        d.get(s.console_url)
        wait_for("the dashboard lists student and trainer",
                 lambda: d.execute_script(
                     "return [...document.querySelectorAll('#users tbody tr')]"
                     ".map(r => r.dataset.user).sort().join(',')") == "student,trainer")
        shown = d.execute_script(
            "return Object.fromEntries([...document.querySelectorAll('#users tbody tr')]"
            ".map(r => [r.dataset.user, r.cells[2].textContent]))")
        if shown != s.vendors:
            fail(f"the DDS column shows {shown}, the nodes run {s.vendors}")
        print(f"web_check: dashboard: users and their DDS {shown}")
        bench["web.page_load_ms"] = d.execute_script(
            "const n = performance.getEntriesByType('navigation')[0];"
            "return n.loadEventEnd - n.startTime;")
        # The plots update (the rate is the bench's web.plot_updates_hz; a loaded machine slows
        # the browser, it must not fail the check).
        f0, n0 = d.execute_script("return [hvt.updates, hvt.frames]")
        time.sleep(2.0)
        f1, n1 = d.execute_script("return [hvt.updates, hvt.frames]")
        if f1 - f0 < 10 or n1 - n0 < 20:
            fail(f"the plots updated {f1 - f0} times and {n1 - n0} frames arrived in 2 s")
        print(f"web_check: dashboard: plots updated {f1 - f0} times in 2 s, {n1 - n0} frames")

        # A port already in use: one line, exit 2.
        port = s.console_url.split(":")[2].split("/")[0]
        busy = subprocess.run([os.path.join(a.build, "nodes/trainer_console/trainer_console"),
                               "--http", port, "--domain", str(a.domain)],
                              capture_output=True, text=True, timeout=30)
        lines = [l for l in (busy.stdout + busy.stderr).splitlines() if l.strip()]
        if busy.returncode != 2 or len(lines) != 1 or port not in lines[0]:
            fail(f"a second console on port {port}: exit {busy.returncode}, {lines}")
        # A command without the token is refused and changes nothing.
        code, body = post(s.console_url, "strategy fd1")
        if code != 403:
            fail(f"a command without the token got {code} {body}, expected 403")
        code, body = post(s.console_url, "strategy fd1", token="0" * 32)
        if code != 403:
            fail(f"a command with a wrong token got {code}, expected 403")
        # Unknown commands and out-of-range parameters: refused with the reason, counted.
        token = s.console_url.split("token=")[1]
        for bad, why in (("teleport", "accepted"), ("param f_tol_N -3", "f_tol_N"),
                         ("wait 3", "terminal command"), ("x" * 70000, "64 KiB")):
            code, body = post(s.console_url, bad, token=token)
            if code not in (400, 413) or why not in body.get("error", ""):
                fail(f"'{bad[:30]}' got {code} {body}")
        if state(s.console_url)["refused"] != 4:
            fail(f"the console counted {state(s.console_url)['refused']} refused commands, not 4")
        # Start a trial, switch the strategy and send a cue from the page.
        d.find_element("id", "start").click()
        wait_for("the trial started (trial 1 in the header)",
                 lambda: d.find_element("id", "trial").text == "1")
        time.sleep(2.0)
        d.execute_script("document.getElementById('strategy').value = 'fd1'")
        d.find_element("id", "applyStrategy").click()
        wait_for("the page confirmed the switch",
                 lambda: "sent: strategy fd1" in d.find_element("id", "status").text)
        time.sleep(1.0)
        d.find_element("css selector", "#cues button[data-cue='1']").click()
        wait_for("the page confirmed the cue",
                 lambda: "sent: cue 1" in d.find_element("id", "status").text)
        time.sleep(2.0)
        d.save_screenshot(os.path.join(out, "dashboard.png"))
        if a.bench_json:
            # Sample → browser, and the console's CPU with the page open and plotting.
            d.execute_script("hvt.latencies = []; hvt.drawn = []")
            c0, w0 = cpu_seconds(s.console.pid), time.monotonic()
            time.sleep(5.0)
            c1, w1 = cpu_seconds(s.console.pid), time.monotonic()
            lat = d.execute_script("return hvt.latencies")
            bench["web.sample_to_browser_ms.p50"] = statistics.median(lat)
            bench["web.sample_to_browser_ms.p95"] = percentile(lat, 95)
            bench["web.sample_to_browser_samples"] = len(lat)
            drawn = d.execute_script("return hvt.drawn")
            bench["web.sample_to_drawn_ms.p50"] = statistics.median(drawn)
            bench["web.sample_to_drawn_ms.p95"] = percentile(drawn, 95)
            bench["web.console_cpu_percent"] = 100.0 * (c1 - c0) / (w1 - w0)
            bench["web.plot_redraw_ms.p50"] = statistics.median(d.execute_script("return hvt.redraw_ms"))
            u0 = d.execute_script("return hvt.updates")
            time.sleep(2.0)
            bench["web.plot_updates_hz"] = (d.execute_script("return hvt.updates") - u0) / 2.0
        d.find_element("id", "stop").click()
        wait_for("eval_logger's feedback picture of trial 1 on the page",
                 lambda: d.execute_script("return document.querySelectorAll('#feedback img').length") > 0,
                 timeout=20)
        wait_for("the TrialResult of trial 1 in the table",
                 lambda: len(d.find_elements("css selector", "#results tbody tr")) > 0, timeout=20)
        time.sleep(1.0)
        d.save_screenshot(os.path.join(out, "dashboard.png"))
        console_errors(d, "the dashboard")
        st = state(s.console_url)
        strategies = st["strategies"]
        if st["refused"] != 4:
            fail(f"the console refused {st['refused'] - 4} of the page's commands")

        # --- The 3D view, during trial 2 --------------------------------------------------
        # The student drills on his own. The start is answered once both people have withdrawn
        # from trial 1's hole and rest (the console's start gate: at most 10 + 30 s).
        for line in ("strategy control", "start"):
            code, body = post(s.console_url, line, token=token, timeout=60)
            if code != 200:
                break
        if code != 200:
            fail(f"starting trial 2 with the token got {code} {body}")
        d.get(s.vr_url)
        wait_for("the 3D view has the skull and the drill",
                 lambda: d.execute_script("return hvtView.meshes") >= 2)
        time.sleep(1.0)
        wait_for("the 3D view shows both users' tools",
                 lambda: len(d.execute_script("return Object.keys(hvtView.tools)")) >= 2)
        p0 = d.execute_script("return hvtView.tools.student")
        r0 = d.execute_script("return hvtView.renders")
        t0 = time.monotonic()
        time.sleep(3.0)
        p1 = d.execute_script("return hvtView.tools.student")
        r1 = d.execute_script("return hvtView.renders")
        moved = sum((x - y) ** 2 for x, y in zip(p0, p1)) ** 0.5
        if moved < 1e-4:
            fail(f"the student's tool did not move in the 3D view ({moved * 1e3:.3f} mm in 3 s)")
        fps = (r1 - r0) / (time.monotonic() - t0)
        bench["web.vr_view_fps"] = fps
        ratio = d.execute_script("return hvtView.pixel_ratio")
        bench["web.vr_view_pixel_ratio"] = ratio
        if a.bench_json:
            bench["web.vr_render_ms.p50"] = statistics.median(d.execute_script("return hvtView.render_ms"))
        print(f"web_check: 3D view: tool moved {moved * 1e3:.1f} mm in 3 s, {fps:.1f} frames/s "
              f"at pixel ratio {ratio}")
        # The trainer's avatar is on the student's screen under FD only.
        if d.execute_script("return hvtView.avatar"):
            fail("the 3D view draws the trainer's avatar under the control strategy")
        legend = lambda: d.find_element("id", "legendTrainer").text
        if "outline" not in legend():
            fail(f"under control the legend names the trainer's tool as '{legend()}'")
        code, body = post(s.console_url, "strategy fd1", token=token)
        if code != 200:
            fail(f"'strategy fd1' got {code} {body}")
        wait_for("the 3D view draws the trainer's avatar under FD v1",
                 lambda: d.execute_script("return hvtView.avatar && hvtView.strategy === 'fd1'"))
        if "avatar" not in legend():
            fail(f"under FD v1 the legend names the trainer's tool as '{legend()}'")
        time.sleep(0.5)
        d.save_screenshot(os.path.join(out, "vr_view.png"))
        console_errors(d, "the 3D view")
        if a.bench_json:  # the same view held at full resolution, for comparison
            sep = "&" if "?" in s.vr_url else "?"
            d.get(f"{s.vr_url}{sep}pixel_ratio=1")
            wait_for("the full-resolution 3D view has its meshes",
                     lambda: d.execute_script("return hvtView.meshes") >= 2)
            time.sleep(1.0)
            r0, t0 = d.execute_script("return hvtView.renders"), time.monotonic()
            time.sleep(3.0)
            bench["web.vr_view_fps_full_resolution"] = (
                (d.execute_script("return hvtView.renders") - r0) / (time.monotonic() - t0))
            console_errors(d, "the full-resolution 3D view")

        # --- A session protocol from the console (one multi-user trial) ---------------------
        post(s.console_url, "stop", token=token)
        time.sleep(2.5)  # the people withdraw
        code, body = post(s.console_url, "protocol multi-user fvl 1", token=token)
        if code != 200:
            fail(f"'protocol multi-user fvl 1' got {code} {body}")
        d.get(s.console_url)
        p = wait_for("the protocol's trial scored and the protocol ended",
                     lambda: (lambda st: st.get("protocol") if st.get("protocol") and
                              not st["protocol"]["running"] else None)(state(s.console_url)),
                     timeout=90, period=0.5)
        if len(p["L"]) != 1 or p["phases"] != ["training"]:
            fail(f"the protocol ran {p}")
        wait_for("the dashboard shows the protocol's progress",
                 lambda: "multi-user" in d.find_element("id", "session").text)
        print(f"web_check: protocol: {p['name']} trial 1 L = {p['L'][0]:.1f} % ({p['reason']})")
        d.execute_script("document.getElementById('session').scrollIntoView({block: 'center'})")
        time.sleep(0.5)
        d.save_screenshot(os.path.join(out, "dashboard_protocol.png"))
        console_errors(d, "the dashboard with a protocol")
    finally:
        d.quit()
        s.stop_nodes(timeout=30)
        s.stop()

    # --- What reached the student's node (its record) ---------------------------------------
    rows = read_csv(os.path.join(out, "student.csv"))
    with open(os.path.join(out, "student.json")) as f:
        stats = json.load(f)
    fd1 = strategies.index("fd1")
    if not any(int(float(r["strategy"])) == fd1 for r in rows):
        fail("the strategy switch from the page never reached the student's node")
    if not any(int(float(r["cue_heard"])) == 1 for r in rows):
        fail("the cue from the page never reached the student's node")
    if stats["loop_allocations"] != 0:
        fail(f"the student's loop allocated {stats['loop_allocations']} times")
    print("web_check: the page's strategy switch and cue reached the student's record")
    # Between trials the student withdraws calmly: no ringing of hand and admittance.
    stop = next((i for i in range(1, len(rows)) if rows[i]["trial_running"] == "0"
                 and rows[i - 1]["trial_running"] == "1"), None)
    if stop is None:
        fail("the trial stop from the page never reached the student's record")
    after = []
    for r in rows[stop:]:
        if r["trial_running"] == "1":
            break
        after.append(abs(float(r["fz"])))
    if max(after) > 50.0:
        fail(f"the student's hand force reached {max(after):.0f} N after the trial (withdraw ≤ 40 N)")
    if a.shots:
        os.makedirs(a.shots, exist_ok=True)
        for n in ("dashboard.png", "vr_view.png", "dashboard_protocol.png"):
            shutil.copy(os.path.join(out, n), os.path.join(a.shots, n))
    if a.bench_json:
        bench["machine"] = os.uname().nodename and f"{os.cpu_count()} cores, {os.uname().sysname} {os.uname().release}"
        with open(a.bench_json, "w") as f:
            json.dump(bench, f, indent=2)
        print(json.dumps(bench, indent=2))
    print("web_check: passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
