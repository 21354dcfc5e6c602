#!/usr/bin/python3
"""Both web servers as real processes against a corpus of hostile requests.

Starts vr_server --http and trainer_console --http (loopback DDS, the vendor of --dds), sends
each server invalid UTF-8 paths, queries, bodies and headers, huge headers, bad methods,
requests without the token, WebSockets with a foreign Origin, truncated requests and raw
garbage, and then checks what a person would: both processes still run, the token URL serves
the page, /api/state (console) and /api/meshes (vr_server) answer 200 with JSON with the
token and 403 without it. With --bad-user, a haptic_node whose --user holds invalid UTF-8
joins first (when haptic_node accepts such a name) and the console must list it flagged.

Exit codes: 0 passed, 1 a check failed, 2 usage.
"""
import argparse
import json
import os
import random
import signal
import socket
import subprocess
import sys
import tempfile
import time


def fail(msg):
    print(f"hostile_requests: FAILED: {msg}", file=sys.stderr)
    raise SystemExit(1)


def wait_for(what, pred, timeout=30.0, period=0.1):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        v = pred()
        if v:
            return v
        time.sleep(period)
    fail(f"{what} (waited {timeout:.0f} s)")


def read(path):
    try:
        with open(path) as f:
            return f.read().strip()
    except OSError:
        return ""


def exchange(port, data, half_close=True, timeout=10.0):
    """Sends raw bytes, reads until the server closes (bounded); returns the answer bytes."""
    s = socket.create_connection(("127.0.0.1", port), timeout=timeout)
    try:
        try:
            s.sendall(data)
            if half_close:
                s.shutdown(socket.SHUT_WR)
        except OSError:  # the server answered and closed before all was sent: read that
            pass
        out = b""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            try:
                b = s.recv(65536)
            except OSError:
                break
            if not b:
                break
            out += b
        return out
    except OSError:
        return b""
    finally:
        s.close()


def status(answer):
    if not answer.startswith(b"HTTP/1.1 "):
        return 0
    try:
        return int(answer[9:12])
    except ValueError:
        return 0


def body(answer):
    return answer.split(b"\r\n\r\n", 1)[1] if b"\r\n\r\n" in answer else b""


def get(port, target, headers=b""):
    return exchange(port, b"GET " + target + b" HTTP/1.1\r\nHost: 127.0.0.1\r\n" + headers +
                    b"Connection: close\r\n\r\n")


def corpus(port, token, lib):
    """(name, bytes, half_close) of every hostile request."""
    t = token.encode()
    host = f"127.0.0.1:{port}".encode()
    rng = random.Random(20260)
    ws = (b"GET /ws?token=" + t + b" HTTP/1.1\r\nHost: " + host +
          b"\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
          b"Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n")
    c = [
        ("invalid UTF-8 library path", b"GET " + lib + b"%ff HTTP/1.1\r\nHost: x\r\n\r\n"),
        ("invalid UTF-8 library path, raw byte", b"GET " + lib + b"\xff\xfe HTTP/1.1\r\n\r\n"),
        ("overlong UTF-8", b"GET " + lib + b"%c0%af%c0%af HTTP/1.1\r\n\r\n"),
        ("surrogate in path", b"GET /%ed%a0%80?token=" + t + b" HTTP/1.1\r\n\r\n"),
        ("NUL in path", b"GET " + lib + b"a%00b HTTP/1.1\r\n\r\n"),
        ("traversal", b"GET " + lib + b"..%2f..%2f..%2fetc%2fpasswd HTTP/1.1\r\n\r\n"),
        ("invalid UTF-8 query", b"GET /api/state?token=" + t + b"&x=%ff%fe HTTP/1.1\r\n\r\n"),
        ("invalid UTF-8 token", b"GET /api/state?token=%ff HTTP/1.1\r\n\r\n"),
        ("invalid UTF-8 header", b"GET / HTTP/1.1\r\nX-Token: \xff\xfe\r\nHost: \xff\r\n\r\n"),
        ("huge header", b"GET / HTTP/1.1\r\nX-Big: " + b"a" * 200000 + b"\r\n\r\n"),
        ("many headers", b"GET / HTTP/1.1\r\n" + b"X-A: b\r\n" * 2000 + b"\r\n"),
        ("huge request line", b"GET /" + b"a" * 100000 + b" HTTP/1.1\r\n\r\n"),
        ("bad method", b"BREW / HTTP/1.1\r\nHost: x\r\n\r\n"),
        ("DELETE the state", b"DELETE /api/state?token=" + t + b" HTTP/1.1\r\n\r\n"),
        ("binary method", b"\xff\xfe\x00 / HTTP/1.1\r\n\r\n"),
        ("no HTTP version", b"GET /\r\n\r\n"),
        ("HTTP/9", b"GET / HTTP/9.9\r\n\r\n"),
        ("absolute URI", b"GET http://evil.example/api/state HTTP/1.1\r\n\r\n"),
        ("state without token", b"GET /api/state HTTP/1.1\r\n\r\n"),
        ("meshes without token", b"GET /api/meshes HTTP/1.1\r\n\r\n"),
        ("command without token", b"POST /api/command HTTP/1.1\r\nContent-Length: 4\r\n\r\nstop"),
        ("invalid UTF-8 command", b"POST /api/command?token=" + t +
         b" HTTP/1.1\r\nContent-Length: 9\r\n\r\n\xff\xfe stop\xc3"),
        ("invalid UTF-8 protocol", b"POST /api/command?token=" + t +
         b" HTTP/1.1\r\nContent-Length: 13\r\n\r\nprotocol \xff\xff\xfe\xfd"),
        ("invalid UTF-8 strategy", b"POST /api/command?token=" + t +
         b" HTTP/1.1\r\nContent-Length: 11\r\n\r\nstrategy \xc3\x28"),
        ("a body over 64 KiB", b"POST /api/command?token=" + t +
         b" HTTP/1.1\r\nContent-Length: 100000\r\n\r\n" + b"\xff" * 100000),
        ("negative length", b"POST /api/command?token=" + t +
         b" HTTP/1.1\r\nContent-Length: -5\r\n\r\nstop"),
        ("chunked garbage", b"POST /api/command?token=" + t +
         b" HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n\xff\r\n"),
        ("WebSocket without token", ws.replace(b"?token=" + t, b"") + b"\r\n"),
        ("WebSocket foreign Origin", ws + b"Origin: http://evil.example\r\n\r\n"),
        ("WebSocket invalid UTF-8 Origin", ws + b"Origin: http://\xff\xfe\r\n\r\n"),
        ("WebSocket garbage frames", ws + b"Origin: http://" + host + b"\r\n\r\n" +
         bytes(rng.randrange(256) for _ in range(5000))),
        ("WebSocket invalid UTF-8 text frame", ws + b"\r\n" + b"\x81\x84\x00\x00\x00\x00\xff\xfe\xfd\xfc"),
        ("truncated request line", b"GET /api/sta"),
        ("truncated headers", b"GET /api/state?token=" + t + b" HTTP/1.1\r\nHost: 12"),
        ("truncated body", b"POST /api/command?token=" + t +
         b" HTTP/1.1\r\nContent-Length: 100\r\n\r\nabc"),
        ("empty", b""),
    ]
    for i in range(5):
        c.append((f"garbage {i}", bytes(rng.randrange(256) for _ in range(rng.randrange(1, 8000)))))
    return c


def check_alive(name, proc, port, token, api):
    if proc.poll() is not None:
        fail(f"{name} exited with {proc.returncode} during the hostile corpus")
    page = get(port, b"/?token=" + token.encode())
    if status(page) != 200 or b"<html" not in body(page).lower():
        fail(f"{name}: the token URL answered {page[:200]!r}")
    ok = get(port, api + b"?token=" + token.encode())
    if status(ok) != 200:
        fail(f"{name}: {api.decode()} with the token answered {ok[:200]!r}")
    try:
        j = json.loads(body(ok))
    except ValueError as e:
        fail(f"{name}: {api.decode()} is not JSON: {e}")
    no = get(port, api)
    if status(no) != 403:
        fail(f"{name}: {api.decode()} without the token answered {status(no)}, expected 403")
    return j


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", required=True, help="the build directory")
    ap.add_argument("--dds", default="cyclonedds", choices=["cyclonedds", "fastdds"])
    ap.add_argument("--domain", type=int, default=100 + os.getpid() % 50)
    ap.add_argument("--bad-user", action="store_true",
                    help="also run a haptic_node whose --user holds invalid UTF-8")
    a = ap.parse_args()
    if not os.path.isdir(a.build):
        print(f"hostile_requests: --build: no such directory '{a.build}'", file=sys.stderr)
        return 2
    out = tempfile.mkdtemp(prefix="hvt_hostile.")
    nodes = os.path.join(a.build, "nodes")
    net = ["--dds", a.dds, "--domain", str(a.domain)]
    procs = []

    def spawn(name, argv):
        log = open(os.path.join(out, f"{name}.log"), "wb")
        p = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        procs.append((name, p))
        return p

    try:
        vr = spawn("vr_server", [f"{nodes}/vr_server/vr_server", *net, "--http", "0",
                                 "--url-file", f"{out}/vr.url", "--quiet"])
        console = spawn("trainer_console", [f"{nodes}/trainer_console/trainer_console", "--http",
                                            "0", "--url-file", f"{out}/console.url", *net])
        servers = []
        for name, proc, url_file, lib, api in (
                ("vr_server", vr, "vr.url", b"/js/three/", b"/api/meshes"),
                ("trainer_console", console, "console.url", b"/js/chart.js/", b"/api/state")):
            url = wait_for(f"{name} printed its URL",
                           lambda: proc.poll() is not None or read(f"{out}/{url_file}"))
            if proc.poll() is not None:
                fail(f"{name} exited with {proc.returncode}: {read(os.path.join(out, name + '.log'))}")
            port = int(url.split(":")[2].split("/")[0])
            token = url.split("token=")[1]
            servers.append((name, proc, port, token, lib, api))
        bad_user_ran = False
        if a.bad_user:
            node = spawn("bad_user", [f"{nodes}/haptic_node/haptic_node", *net, "--scene",
                                      "drilling", "--user", os.fsdecode(b"bad\xff\xfename"),
                                      "--role", "student", "--operator", "student:seed=1",
                                      "--sound", "off", "--duration", "20", "--quiet"])
            time.sleep(2.0)
            bad_user_ran = node.poll() is None
            print(f"hostile_requests: haptic_node with an invalid UTF-8 --user "
                  f"{'runs' if bad_user_ran else f'exited {node.returncode} (refused the name)'}")
        for name, proc, port, token, lib, api in servers:
            answered = {}
            for what, data in corpus(port, token, lib):
                r = exchange(port, data)
                answered[what] = status(r)
                b = body(r)
                if status(r) >= 400 and b and b.lstrip().startswith(b"{"):
                    try:
                        json.loads(b)
                    except ValueError:
                        fail(f"{name}: '{what}' got a JSON error body that does not parse: {b[:200]!r}")
                if proc.poll() is not None:
                    fail(f"{name} exited with {proc.returncode} after '{what}'")
            for what in ("state without token", "meshes without token", "command without token"):
                if answered[what] not in (403, 404, 405):
                    fail(f"{name}: '{what}' answered {answered[what]}")
            if answered["invalid UTF-8 library path"] != 404:
                fail(f"{name}: the invalid UTF-8 library path answered {answered['invalid UTF-8 library path']}")
            j = check_alive(name, proc, port, token, api)
            print(f"hostile_requests: {name} ({a.dds}) answered {len(answered)} hostile "
                  f"requests and still serves the page and {api.decode()}")
            if name == "trainer_console" and bad_user_ran:
                users = wait_for("the console lists the user with the invalid name",
                                 lambda: [u for u in json.loads(body(get(
                                     port, api + b"?token=" + token.encode())))["users"]
                                     if not u["name_valid"]], timeout=20)
                print(f"hostile_requests: the console shows the invalid name as {users[0]['name']!r}")
        print("hostile_requests: passed")
        return 0
    finally:
        for name, p in procs:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for name, p in procs:
            try:
                p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                p.kill()


if __name__ == "__main__":
    sys.exit(main())
