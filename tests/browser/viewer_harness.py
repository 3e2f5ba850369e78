#!/usr/bin/env python3
"""Opens the report's viewer (report/viewer.html) in headless Chromium and collects what its test
script (viewer_test.js, loaded by the page through ?test=) posts back. Standard library only.

With --screenshot FILE: Chromium's own screenshot of the page (no test script) instead.
Serves ROOT (the report folder) on 127.0.0.1 at a free port, plus
  GET  /__test__/viewer_test.js   the test script (this folder's)
  POST /__result__/<name>         a result file, written to OUT/<name>
  POST /__done__                  the test's summary (JSON), written to OUT/done.json; ends the run
then runs Chromium (SwiftShader WebGL2) on viewer.html?scene=S&test=/__test__/viewer_test.js&QUERY,
with its console on stderr (OUT/chromium.log). Exit 0 when the page posted /__done__, 1 when it did
not within --timeout seconds (Chromium is then stopped), 2 on bad usage.
"""
import argparse
import http.server
import os
import re
import subprocess
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--root", required=True, help="report folder to serve")
    ap.add_argument("--out", required=True, help="folder for the posted results")
    ap.add_argument("--chromium", default="chromium", help="Chromium executable")
    ap.add_argument("--scene", default="0")
    ap.add_argument("--query", default="", help="more URL parameters (a=b&c=d)")
    ap.add_argument("--timeout", type=float, default=300)
    ap.add_argument("--width", type=int, default=1400)
    ap.add_argument("--height", type=int, default=900)
    ap.add_argument("--screenshot", help="instead of the test: Chromium's --screenshot of the page "
                    "(without ?test=) into this PNG, after --virtual-time-budget")
    a = ap.parse_args()
    if not os.path.isfile(os.path.join(a.root, "viewer.html")):
        print(f"viewer_harness: error: {a.root}: no viewer.html", file=sys.stderr)
        return 2
    os.makedirs(a.out, exist_ok=True)
    done = threading.Event()
    root = os.path.abspath(a.root)

    class Handler(http.server.SimpleHTTPRequestHandler):
        def __init__(self, *args, **kw):
            super().__init__(*args, directory=root, **kw)

        def log_message(self, *args):
            pass

        def do_GET(self):
            if self.path.startswith("/__test__/"):
                name = os.path.basename(self.path.split("?")[0])
                path = os.path.join(HERE, name)
                if not re.fullmatch(r"[\w.-]+\.js", name) or not os.path.isfile(path):
                    self.send_error(404)
                    return
                body = open(path, "rb").read()
                self.send_response(200)
                self.send_header("Content-Type", "text/javascript")
                self.send_header("Content-Length", str(len(body)))
                self.end_headers()
                self.wfile.write(body)
                return
            super().do_GET()

        def do_POST(self):
            n = int(self.headers.get("Content-Length", "0"))
            body = self.rfile.read(n)
            if self.path == "/__done__":
                name = "done.json"
            elif self.path.startswith("/__result__/"):
                name = self.path[len("/__result__/"):]
                if not re.fullmatch(r"[\w.-]+", name):
                    self.send_error(400)
                    return
            else:
                self.send_error(404)
                return
            with open(os.path.join(a.out, name), "wb") as f:
                f.write(body)
            self.send_response(200)
            self.send_header("Content-Length", "0")
            self.end_headers()
            if name == "done.json":
                done.set()

    srv = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
    threading.Thread(target=srv.serve_forever, daemon=True).start()
    port = srv.server_address[1]
    url = f"http://127.0.0.1:{port}/viewer.html?scene={a.scene}"
    if not a.screenshot:
        url += "&test=/__test__/viewer_test.js"
    if a.query:
        url += "&" + a.query
    profile = os.path.join(a.out, "chromium-profile")
    cmd = [a.chromium, "--headless", "--no-sandbox", "--use-angle=swiftshader",
           "--enable-unsafe-swiftshader", "--disable-gpu-sandbox", "--no-first-run",
           "--disable-background-timer-throttling", "--disable-renderer-backgrounding",
           "--enable-logging=stderr", "--v=0", f"--user-data-dir={profile}",
           f"--window-size={a.width},{a.height}", url]
    if a.screenshot:
        cmd[1:1] = [f"--screenshot={os.path.abspath(a.screenshot)}", "--hide-scrollbars",
                    "--virtual-time-budget=60000", "--run-all-compositor-stages-before-draw"]
    log = open(os.path.join(a.out, "chromium.log"), "wb")
    t0 = time.time()
    proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    if a.screenshot:
        try:
            proc.wait(a.timeout)
        except subprocess.TimeoutExpired:
            pass
        ok = proc.returncode == 0 and os.path.isfile(a.screenshot)
    else:
        ok = done.wait(a.timeout)
    proc.terminate()
    try:
        proc.wait(10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
    srv.shutdown()
    print(f"viewer_harness: {url}: {'done' if ok else 'no result'} after {time.time() - t0:.1f} s")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
