#!/usr/bin/python3
"""The trainer's command while others hold the dashboard's server (issue 20, item 3).

Starts trainer_console --http and, for --seconds,
holds from other loopback addresses: --idle idle TCP connections (127.0.0.2, no byte sent),
--slow connections sending their headers at 1 byte/s (127.0.0.3) and --ws WebSockets with
the token and the page's Origin (127.0.0.4); each is reopened as soon as the server closes it.
The flood runs in a child process (its threads never share an interpreter lock with the
measurement).
Meanwhile the trainer at 127.0.0.1 sends an authenticated harmless command (`status`) every
--period s, each with a 5 s bound (a command not answered within it counts as 5000 ms), and
the bench writes web.command_ms_under_flood.{p50,p99,max}, the same without the flood
(web.command_ms_idle.*) and what the flood held, as JSON (--bench-json, else stdout).

Exit codes: 0 measured, 1 the server died or never answered, 2 usage.
"""
import argparse
import json
import os
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time

BOUND_S = 5.0


def fail(msg):
    print(f"web_flood_bench: FAILED: {msg}", file=sys.stderr)
    raise SystemExit(1)


def percentile(xs, p):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(p / 100 * (len(xs) - 1))))]


def connect(port, source, timeout=BOUND_S):
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    s.settimeout(timeout)
    s.bind((source, 0))
    s.connect(("127.0.0.1", port))
    return s


class Flood:
    """Holds connections of one kind from one source address until stop."""

    def __init__(self, kind, n, port, token, source):
        self.kind, self.n, self.port, self.token, self.source = kind, n, port, token, source
        self.stop = threading.Event()
        self.opened = self.closed_by_server = self.refused = 0
        self.lock = threading.Lock()
        self.threads = [threading.Thread(target=self.hold, daemon=True) for _ in range(n)]

    def start(self):
        for t in self.threads:
            t.start()

    def count(self, field):
        with self.lock:
            setattr(self, field, getattr(self, field) + 1)

    def hold(self):
        while not self.stop.is_set():
            try:
                s = connect(self.port, self.source)
            except OSError:
                self.count("refused")
                self.stop.wait(0.05)
                continue
            self.count("opened")
            try:
                self.hold_one(s)
            except OSError:
                pass
            finally:
                s.close()

    def server_closed(self, s, wait):
        s.settimeout(wait)
        try:
            b = s.recv(4096)
        except socket.timeout:
            return False
        if not b or b.startswith(b"HTTP/1.1 5") or b.startswith(b"HTTP/1.1 4"):
            self.count("closed_by_server")
            return True
        return False

    def hold_one(self, s):
        if self.kind == "idle":
            while not self.stop.is_set():
                if self.server_closed(s, 0.5):
                    return
        elif self.kind == "slow":
            req = b"GET /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: " + b"a" * 10000
            for ch in req:
                if self.stop.is_set():
                    return
                s.sendall(bytes([ch]))
                if self.server_closed(s, 1.0):
                    return
        else:  # ws
            host = f"127.0.0.1:{self.port}".encode()
            s.sendall(b"GET /ws?token=" + self.token.encode() + b" HTTP/1.1\r\nHost: " + host +
                      b"\r\nOrigin: http://" + host + b"\r\nUpgrade: websocket\r\n"
                      b"Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                      b"Sec-WebSocket-Version: 13\r\n\r\n")
            s.settimeout(BOUND_S)
            head = s.recv(4096)
            if not head.startswith(b"HTTP/1.1 101"):
                self.count("closed_by_server")
                self.stop.wait(0.2)
                return
            while not self.stop.is_set():  # read (and drop) the frames, as a browser would
                s.settimeout(0.5)
                try:
                    if not s.recv(65536):
                        self.count("closed_by_server")
                        return
                except socket.timeout:
                    pass

    def end(self):
        self.stop.set()
        for t in self.threads:
            t.join(timeout=BOUND_S + 2)


def command_ms(port, token):
    body = b"status"
    req = (b"POST /api/command?token=" + token.encode() + b" HTTP/1.1\r\nHost: 127.0.0.1\r\n"
           b"Content-Length: " + str(len(body)).encode() + b"\r\nConnection: close\r\n\r\n" + body)
    t0 = time.monotonic()
    try:
        s = connect(port, "127.0.0.1")
        s.sendall(req)
        answer = b""
        while True:
            b = s.recv(4096)
            if not b:
                break
            answer += b
        s.close()
    except OSError:
        return BOUND_S * 1000.0, 0
    ms = (time.monotonic() - t0) * 1000.0
    code = int(answer[9:12]) if answer.startswith(b"HTTP/1.1 ") else 0
    return (ms if code else BOUND_S * 1000.0), code


def measure(port, token, seconds, period, proc):
    xs, codes = [], {}
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if proc.poll() is not None:
            fail(f"the server exited with {proc.returncode}")
        ms, code = command_ms(port, token)
        xs.append(ms)
        codes[code] = codes.get(code, 0) + 1
        time.sleep(period)
    return xs, codes


def flood_child(port, token, idle, slow, ws, seconds):
    """The flood for `seconds` (its own process); prints what it held as JSON."""
    floods = [Flood("idle", idle, port, token, "127.0.0.2"),
              Flood("slow", slow, port, token, "127.0.0.3"),
              Flood("ws", ws, port, token, "127.0.0.4")]
    for f in floods:
        f.start()
    time.sleep(seconds)
    for f in floods:
        f.end()
    print(json.dumps({f.kind: {"connections": f.n, "source": f.source, "opened": f.opened,
                               "closed_by_server": f.closed_by_server,
                               "connect_failed": f.refused} for f in floods}))
    return 0


def main():
    if len(sys.argv) == 8 and sys.argv[1] == "--flood-child":
        return flood_child(int(sys.argv[2]), sys.argv[3], *map(int, sys.argv[4:7]),
                           float(sys.argv[7]))
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", required=True, help="the build directory")
    ap.add_argument("--dds", default="cyclonedds", choices=["cyclonedds", "fastdds"])
    ap.add_argument("--domain", type=int, default=200 + os.getpid() % 30)
    ap.add_argument("--idle", type=int, default=200)
    ap.add_argument("--slow", type=int, default=10)
    ap.add_argument("--ws", type=int, default=6)
    ap.add_argument("--seconds", type=float, default=20.0, help="flood time (bounded)")
    ap.add_argument("--period", type=float, default=0.1, help="between two commands [s]")
    ap.add_argument("--bench-json", help="write the figures here")
    a = ap.parse_args()
    if not os.path.isdir(a.build):
        print(f"web_flood_bench: --build: no such directory '{a.build}'", file=sys.stderr)
        return 2
    out = tempfile.mkdtemp(prefix="hvt_flood.")
    argv = [f"{a.build}/nodes/trainer_console/trainer_console","--http", "0", "--url-file", f"{out}/url", "--dds", a.dds, "--domain", str(a.domain)]
    log = open(f"{out}/server.log", "wb")
    proc = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    child = None
    try:
        end = time.monotonic() + 30
        url = ""
        while not url and time.monotonic() < end and proc.poll() is None:
            try:
                url = open(f"{out}/url").read().strip()
            except OSError:
                time.sleep(0.1)
        if not url:
            fail(f"the server printed no URL: {open(f'{out}/server.log').read()}")
        port = int(url.split(":")[2].split("/")[0])
        token = url.split("token=")[1]
        idle_xs, _ = measure(port, token, 3.0, a.period, proc)
        child = subprocess.Popen([sys.executable, os.path.abspath(__file__), "--flood-child",
                                  str(port), token, str(a.idle), str(a.slow), str(a.ws),
                                  str(a.seconds + 3.0)], stdout=subprocess.PIPE)
        time.sleep(2.0)  # the flood in place before the first command
        xs, codes = measure(port, token, a.seconds, a.period, proc)
        try:
            held = json.loads(child.communicate(timeout=a.seconds + BOUND_S + 15)[0])
        except (subprocess.TimeoutExpired, ValueError):
            fail("the flood did not end and report")
        if proc.poll() is not None:
            fail(f"the server exited with {proc.returncode}")
        r = {
            "web.command_ms_under_flood.p50": statistics.median(xs),
            "web.command_ms_under_flood.p99": percentile(xs, 99),
            "web.command_ms_under_flood.max": max(xs),
            "web.command_under_flood.samples": len(xs),
            "web.command_under_flood.status": {str(k): v for k, v in sorted(codes.items())},
            "web.command_ms_idle.p50": statistics.median(idle_xs),
            "web.command_ms_idle.p99": percentile(idle_xs, 99),
            "flood": held,
            "flood_seconds": a.seconds,
            "command": " ".join(["web_flood_bench.py"] + sys.argv[1:]),
            "machine": f"{os.cpu_count()} cores, {os.uname().sysname} {os.uname().release}",
        }
        text = json.dumps(r, indent=2)
        if a.bench_json:
            with open(a.bench_json, "w") as f:
                f.write(text + "\n")
        print(text)
        return 0
    finally:
        if child is not None and child.poll() is None:
            child.kill()
        if proc.poll() is None:
            proc.send_signal(signal.SIGTERM)
            try:
                proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                proc.kill()


if __name__ == "__main__":
    sys.exit(main())
