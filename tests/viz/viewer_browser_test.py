#!/usr/bin/python3
"""Browser test of the HTML replay viewer (docs/viewer.md).

Builds episode records by hand, turns them into a viewer with `areq replay`, loads it in
headless Chromium driven over the DevTools protocol (--remote-debugging-pipe: the browser reads
NUL-terminated JSON commands on fd 3 and writes replies and events on fd 4), steps it through
its test hook (window.viewer), the keyboard, the scrubber, the play button and the episode
selector, takes screenshots of the grid canvas and checks their pixels against the palette the
page was built with: agents move between steps, goals vanish when collected, a collision is
framed in red, the field-of-view toggle tints exactly the 11x11 window. A viewer of
`areq rollout` output is loaded too. The page must log no console errors or warnings, throw no
exceptions and load nothing but its own file (it works offline).

Standard library only (Debian's /usr/bin/python3). Screenshots are kept in --out.
Usage: viewer_browser_test.py --areq build/areq --browser chromium --out DIR
"""

import argparse
import base64
import json
import os
import select
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time
import urllib.parse
import zlib

# ---------------------------------------------------------------------------------------------
# PNG decoding (8-bit RGB / RGBA, non-interlaced: what Chromium's screenshots are).


def decode_png(data):
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    pos, idat, width = 8, b"", None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            width, height, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or ctype not in (2, 6) or interlace != 0:
                raise ValueError("unsupported PNG: depth %d colour type %d interlace %d"
                                 % (depth, ctype, interlace))
            bpp = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            break
    raw = zlib.decompress(idat)
    stride = width * bpp
    rows, prev = [], bytearray(stride)
    for y in range(height):
        ftype = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if ftype == 1:
            for i in range(bpp, stride):
                line[i] = (line[i] + line[i - bpp]) & 255
        elif ftype == 2:
            for i in range(stride):
                line[i] = (line[i] + prev[i]) & 255
        elif ftype == 3:
            for i in range(stride):
                left = line[i - bpp] if i >= bpp else 0
                line[i] = (line[i] + ((left + prev[i]) >> 1)) & 255
        elif ftype == 4:
            for i in range(stride):
                a = line[i - bpp] if i >= bpp else 0
                b = prev[i]
                c = prev[i - bpp] if i >= bpp else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pred) & 255
        elif ftype != 0:
            raise ValueError("bad PNG filter %d" % ftype)
        rows.append(bytes(line))
        prev = line
    return Image(width, height, bpp, rows)


class Image:
    def __init__(self, width, height, bpp, rows):
        self.width, self.height, self.bpp, self.rows = width, height, bpp, rows

    def pixel(self, x, y):
        x, y = int(x), int(y)
        if not (0 <= x < self.width and 0 <= y < self.height):
            raise IndexError("pixel (%d, %d) outside %dx%d" % (x, y, self.width, self.height))
        r = self.rows[y]
        return tuple(r[x * self.bpp:x * self.bpp + 3])

    def region_differs(self, other, x0, y0, x1, y1):
        """Number of pixels in [x0, x1) x [y0, y1) that differ between the two images."""
        n = 0
        for y in range(max(y0, 0), min(y1, self.height)):
            a, b = self.rows[y], other.rows[y]
            for x in range(max(x0, 0), min(x1, self.width)):
                if a[x * self.bpp:x * self.bpp + 3] != b[x * other.bpp:x * other.bpp + 3]:
                    n += 1
        return n


def hex_rgb(h):
    return (int(h[1:3], 16), int(h[3:5], 16), int(h[5:7], 16))


# ---------------------------------------------------------------------------------------------
# Chromium over the DevTools pipe.


class Browser:
    def __init__(self, binary, log_path):
        self.profile = tempfile.mkdtemp(prefix="areq-viewer-test-")
        to_browser_r, self.to_browser = os.pipe()
        self.from_browser, from_browser_w = os.pipe()

        def child_fds():  # runs in the child: the pipe ends become fds 3 and 4
            a, b = os.dup(to_browser_r), os.dup(from_browser_w)
            os.dup2(a, 3)
            os.dup2(b, 4)

        args = [binary, "--headless", "--no-sandbox", "--disable-gpu", "--remote-debugging-pipe",
                "--user-data-dir=" + self.profile, "--no-first-run", "--no-default-browser-check",
                "--disable-extensions", "--disable-background-networking", "--disable-dev-shm-usage",
                "--disable-features=Translate,MediaRouter", "--hide-scrollbars", "--mute-audio",
                "--force-device-scale-factor=1", "about:blank"]
        self.log = open(log_path, "w")
        self.proc = subprocess.Popen(args, preexec_fn=child_fds, pass_fds=(3, 4),
                                     stdin=subprocess.DEVNULL, stdout=self.log,
                                     stderr=subprocess.STDOUT, start_new_session=True)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self.buffer = b""
        self.next_id = 0
        self.events = []
        self.session = None

    def send(self, method, params=None, session=True, timeout=30):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session and self.session:
            msg["sessionId"] = self.session
        os.write(self.to_browser, json.dumps(msg).encode() + b"\0")
        reply = self._read_until(lambda m: m.get("id") == self.next_id, timeout, method)
        if "error" in reply:
            raise RuntimeError("%s failed: %s" % (method, reply["error"]))
        return reply.get("result", {})

    def wait_event(self, method, timeout=30):
        for i, e in enumerate(self.events):
            if e.get("method") == method:
                return self.events.pop(i)
        return self._read_until(lambda m: m.get("method") == method, timeout, method, keep=False)

    def _read_until(self, done, timeout, what, keep=True):
        deadline = time.time() + timeout
        while True:
            while b"\0" in self.buffer:
                raw, self.buffer = self.buffer.split(b"\0", 1)
                msg = json.loads(raw)
                if done(msg):
                    return msg
                if "method" in msg:
                    self.events.append(msg)
            if time.time() > deadline:
                raise TimeoutError("no answer from the browser for " + what)
            ready, _, _ = select.select([self.from_browser], [], [], 0.5)
            if ready:
                chunk = os.read(self.from_browser, 1 << 20)
                if not chunk:
                    raise RuntimeError("the browser closed the DevTools pipe (see %s)"
                                       % self.log.name)
                self.buffer += chunk

    def pump(self, seconds):
        """Collects events for a while."""
        try:
            self._read_until(lambda m: False, seconds, "events")
        except TimeoutError:
            pass

    def close(self):
        try:
            self.send("Browser.close", session=False, timeout=10)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait()
        self.log.close()
        shutil.rmtree(self.profile, ignore_errors=True)


class Page:
    """One tab: navigation, evaluation, screenshots, and every error it reports."""

    def __init__(self, browser):
        self.b = browser
        target = browser.send("Target.createTarget", {"url": "about:blank"}, session=False)
        attached = browser.send("Target.attachToTarget",
                                {"targetId": target["targetId"], "flatten": True}, session=False)
        browser.session = attached["sessionId"]
        for domain in ("Page", "Runtime", "Log", "Network"):
            browser.send(domain + ".enable")
        browser.send("Emulation.setDeviceMetricsOverride",
                     {"width": 1100, "height": 1000, "deviceScaleFactor": 1, "mobile": False})

    def goto(self, url):
        self.b.send("Page.navigate", {"url": url})
        self.b.wait_event("Page.loadEventFired")

    def eval(self, expression):
        r = self.b.send("Runtime.evaluate",
                        {"expression": expression, "returnByValue": True, "awaitPromise": True})
        if "exceptionDetails" in r:
            raise RuntimeError("page threw on %r: %s" % (expression, r["exceptionDetails"]))
        return r["result"].get("value")

    def key(self, key, code, vk):
        for kind in ("keyDown", "keyUp"):
            self.b.send("Input.dispatchKeyEvent",
                        {"type": kind, "key": key, "code": code, "windowsVirtualKeyCode": vk})

    def grid_shot(self, path):
        """Screenshot of the grid canvas's content box; returns (image, origin x, origin y)."""
        r = self.eval("(() => { const g = document.getElementById('grid');"
                      " const b = g.getBoundingClientRect();"
                      " return [b.left + g.clientLeft, b.top + g.clientTop,"
                      " g.clientWidth, g.clientHeight]; })()")
        clip = {"x": r[0], "y": r[1], "width": r[2], "height": r[3], "scale": 1}
        shot = self.b.send("Page.captureScreenshot", {"format": "png", "clip": clip})
        data = base64.b64decode(shot["data"])
        with open(path, "wb") as f:
            f.write(data)
        return decode_png(data), r[0], r[1]

    def page_shot(self, path):
        shot = self.b.send("Page.captureScreenshot", {"format": "png"})
        with open(path, "wb") as f:
            f.write(base64.b64decode(shot["data"]))

    def problems(self):
        """Console errors and warnings, exceptions, error log entries, non-file requests."""
        out = []
        for e in self.b.events:
            m, p = e.get("method"), e.get("params", {})
            if m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "warning", "assert"):
                out.append("console.%s: %s" % (p["type"],
                                               " ".join(str(a.get("value")) for a in p["args"])))
            elif m == "Runtime.exceptionThrown":
                d = p["exceptionDetails"]
                out.append("exception: %s %s" % (d.get("text"),
                                                 d.get("exception", {}).get("description", "")))
            elif m == "Log.entryAdded" and p["entry"]["level"] in ("error", "warning"):
                out.append("log %s: %s" % (p["entry"]["level"], p["entry"]["text"]))
            elif m == "Network.requestWillBeSent":
                url = p["request"]["url"]
                if not (url.startswith("file://") or url.startswith("data:")
                        or url == "about:blank"):
                    out.append("network request: " + url)
        return out

    def clear_events(self):
        self.b.events.clear()


# ---------------------------------------------------------------------------------------------
# Hand-built episodes (DESIGN §2 record format).


def room(rows, cols, walls=()):
    g = [["." for _ in range(cols)] for _ in range(rows)]
    for r in range(rows):
        for c in range(cols):
            if r in (0, rows - 1) or c in (0, cols - 1) or (r, c) in walls:
                g[r][c] = "#"
    return ["".join(row) for row in g]


def step(actions, agents, collected=(), collisions=(), reward=-1.0):
    return {"actions": actions, "agents": agents, "collected": list(collected),
            "collisions": list(collisions), "reward": reward}


# Episode 0: 15x15 room, wall at (11, 9). Agent 0 walks right from (2,2) and collects goal 0 at
# t=3, then down; agent 1 walks left from (12,12), collects goal 2 at t=3, then bumps into the
# wall at t=4 (one collision). Goal 1 at (7,7) stays.
EPISODE_A = {
    "seed": 11, "rows": 15, "cols": 15, "grid": room(15, 15, {(11, 9)}),
    "agents": [[2, 2], [12, 12]], "goals": [[2, 5], [7, 7], [12, 9]],
    "steps": [
        step([4, 3], [[2, 3], [12, 11]]),
        step([4, 3], [[2, 4], [12, 10]]),
        step([4, 3], [[2, 5], [12, 9]], collected=[0, 2], reward=9.0),
        dict(step([2, 1], [[3, 5], [12, 9]], collisions=[1], reward=-2.0),
             q=[[0.1, 0.2, 0.9, 0.0, -0.5], [0.3, 1.25, 0.2, 0.1, 0.0]]),
        step([2, 0], [[4, 5], [12, 9]]),
    ],
    "terminated": False,
}
# Episode 1: 9x11 room, three agents, one goal collected at once.
EPISODE_B = {
    "seed": 12, "rows": 9, "cols": 11, "grid": room(9, 11),
    "agents": [[1, 1], [4, 5], [7, 9]], "goals": [[1, 2]],
    "steps": [step([4, 0, 0], [[1, 2], [4, 5], [7, 9]], collected=[0], reward=4.0)],
    "terminated": True,
}


# ---------------------------------------------------------------------------------------------


class Checks:
    def __init__(self):
        self.failures, self.count = [], 0

    def check(self, ok, what):
        self.count += 1
        print(("ok   " if ok else "FAIL ") + what, flush=True)
        if not ok:
            self.failures.append(what)

    def close_colour(self, got, want, what, tol=3):
        self.check(all(abs(a - b) <= tol for a, b in zip(got, want)),
                   "%s: pixel %s, expected %s" % (what, got, want))

    def not_colour(self, got, want, what, tol=3):
        self.check(not all(abs(a - b) <= tol for a, b in zip(got, want)),
                   "%s: pixel %s, expected anything but %s" % (what, got, want))


def run(cmd):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        raise RuntimeError("%s failed (%d):\n%s" % (" ".join(cmd), r.returncode, r.stdout))
    return r.stdout


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--areq", required=True)
    ap.add_argument("--browser", default="chromium")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    def give_up(signum, frame):
        raise TimeoutError("the browser test took more than 240 s")

    signal.signal(signal.SIGALRM, give_up)  # raised inside main, so the browser is closed
    signal.alarm(240)
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    browser_bin = shutil.which(args.browser)
    if browser_bin is None:
        print("FAIL no browser '%s' on PATH (scripts/setup.sh installs Debian's chromium)"
              % args.browser)
        return 1

    fixture = os.path.join(out, "fixture.jsonl")
    with open(fixture, "w") as f:
        f.write(json.dumps(EPISODE_A) + "\n" + json.dumps(EPISODE_B) + "\n")
    viewer = os.path.join(out, "viewer.html")
    run([args.areq, "replay", fixture, "-o", viewer])
    rollout = os.path.join(out, "rollout.jsonl")
    run([args.areq, "rollout", "--scenario", "small", "--episodes", "4", "--seed", "3",
         "--out", rollout])
    rollout_html = os.path.join(out, "rollout.html")
    run([args.areq, "replay", rollout, "-o", rollout_html])

    c = Checks()
    browser = Browser(browser_bin, os.path.join(out, "chromium.log"))
    try:
        page = Page(browser)

        # The error collector itself: a page that logs an error and throws must be caught.
        page.goto("data:text/html," + urllib.parse.quote(
            "<script>console.error('probe'); setTimeout(() => { throw new Error('probe2'); }, 0)"
            "</script>"))
        browser.pump(0.5)
        c.check(len(page.problems()) >= 2, "the error collector sees a console.error and a throw")
        page.clear_events()

        page.goto("file://" + viewer)
        st = page.eval("window.viewer && viewer.state()")
        c.check(st is not None, "the page defines window.viewer")
        c.check(st["episodes"] == 2 and st["t"] == 0 and st["steps"] == 5,
                "two episodes, the first at t=0 of 5 steps (got %s)" % st)
        pal = page.eval("viewer.palette")
        agent = [hex_rgb(h) for h in pal["agents"]]
        goal, free, free_fov = hex_rgb(pal["goal"]), hex_rgb(pal["free"]), hex_rgb(pal["free_fov"])
        collision = hex_rgb(pal["collision"])

        def cell_px(img, ox, oy, row, col, dx, dy):
            r = page.eval("viewer.cellRect(%d, %d)" % (row, col))
            return img.pixel(r["x"] - ox + dx, r["y"] - oy + dy), r["size"]

        # Step 0 -> 1: the agents' pixels move.
        img0, ox, oy = page.grid_shot(os.path.join(out, "step0.png"))
        size = page.eval("viewer.cellRect(0, 0)")["size"]
        corner, centre = 2, size // 2
        c.check(size >= 14, "cells are at least 14 px (got %d)" % size)
        c.close_colour(cell_px(img0, ox, oy, 2, 2, corner, corner)[0], agent[0], "t=0 agent 0 at (2,2)")
        c.close_colour(cell_px(img0, ox, oy, 12, 12, corner, corner)[0], agent[1],
                       "t=0 agent 1 at (12,12)")
        c.close_colour(cell_px(img0, ox, oy, 2, 3, corner, corner)[0], free, "t=0 (2,3) is free")
        st = page.eval("viewer.step()")
        c.check(st["t"] == 1 and st["agents"] == [[2, 3], [12, 11]],
                "step() -> t=1, agents at (2,3) (12,11) (got %s)" % st["agents"])
        img1, _, _ = page.grid_shot(os.path.join(out, "step1.png"))
        c.close_colour(cell_px(img1, ox, oy, 2, 3, corner, corner)[0], agent[0], "t=1 agent 0 at (2,3)")
        c.not_colour(cell_px(img1, ox, oy, 2, 2, corner, corner)[0], agent[0], "t=1 agent 0 left (2,2)")
        c.close_colour(cell_px(img1, ox, oy, 12, 11, corner, corner)[0], agent[1],
                       "t=1 agent 1 at (12,11)")
        c.check(img0.region_differs(img1, 0, 0, img0.width, img0.height) > 0,
                "the picture changes between t=0 and t=1")

        # Goals vanish when collected; a collision is framed in red.
        page.eval("viewer.seek(2)")
        img2, _, _ = page.grid_shot(os.path.join(out, "step2.png"))
        c.close_colour(cell_px(img2, ox, oy, 2, 5, centre, centre)[0], goal, "t=2 goal 0 at (2,5)")
        st = page.eval("viewer.seek(4)")
        c.check(st["goals_alive"] == [False, True, False] and st["goals_found"] == 2,
                "t=4: goals 0 and 2 collected (got %s)" % st["goals_alive"])
        c.check("collisions 1 (agents 1)" in st["status"] and "reward -2" in st["status"],
                "t=4 status shows reward -2 and agent 1's collision (got %r)" % st["status"])
        img4, _, _ = page.grid_shot(os.path.join(out, "step4.png"))
        c.not_colour(cell_px(img4, ox, oy, 2, 5, centre, centre)[0], goal,
                     "t=4 goal 0 at (2,5) is gone")
        c.close_colour(cell_px(img4, ox, oy, 7, 7, centre, centre)[0], goal, "t=4 goal 1 at (7,7) is still there")
        c.close_colour(cell_px(img4, ox, oy, 12, 9, 2, 2)[0], collision, "t=4 agent 1 framed in red")
        c.close_colour(cell_px(img4, ox, oy, 12, 9, 8, 8)[0], agent[1],
                       "t=4 agent 1's square inside the frame")

        # The field-of-view toggle tints exactly agent 0's 11x11 window (agent 0 at (3,5): rows
        # 0..8, columns 0..10 of the 15x15 grid).
        page.eval("viewer.setFov(-1)")
        off, _, _ = page.grid_shot(os.path.join(out, "fov_off.png"))
        st = page.eval("viewer.setFov(0)")
        c.check(st["fov"] == 0, "setFov(0) selects agent 0")
        on, _, _ = page.grid_shot(os.path.join(out, "fov_on.png"))
        c.check(on.region_differs(off, 0, 0, on.width, on.height) > 0, "the FOV toggle changes the image")
        c.close_colour(cell_px(off, ox, oy, 6, 9, corner, corner)[0], free, "FOV off: (6,9) free")
        c.close_colour(cell_px(on, ox, oy, 6, 9, corner, corner)[0], free_fov, "FOV on: (6,9) tinted")
        c.close_colour(cell_px(on, ox, oy, 8, 10, corner, corner)[0], free_fov,
                       "FOV on: (8,10), the window's corner, tinted")
        c.close_colour(cell_px(on, ox, oy, 9, 10, corner, corner)[0], free, "FOV on: (9,10) outside, untinted")
        c.close_colour(cell_px(on, ox, oy, 8, 11, corner, corner)[0], free, "FOV on: (8,11) outside, untinted")
        below = int(page.eval("viewer.cellRect(10, 0)")["y"] - oy)
        c.check(on.region_differs(off, 0, below, on.width, on.height) == 0,
                "FOV on: rows 10.. unchanged")
        page.eval("viewer.setFov(-1)")

        # A step with recorded Q-values shows the selected agent's, the chosen action starred;
        # a step without them shows none.
        page.eval("viewer.seek(4)")
        st = page.eval("viewer.setFov(1)")
        c.check("Q stay 0.300  up 1.250*  down 0.200  left 0.100  right 0.000" in st["status"],
                "t=4 agent 1's Q-values, 'up' starred (got %r)" % st["status"])
        st = page.eval("viewer.seek(3)")
        c.check("agent 1: action left" in st["status"] and "Q " not in st["status"],
                "t=3 has no Q-values (got %r)" % st["status"])
        page.eval("viewer.setFov(-1)")

        # Keyboard, scrubber, play button, episode selector.
        page.eval("viewer.seek(1); document.activeElement && document.activeElement.blur()")
        page.key("ArrowRight", "ArrowRight", 39)
        c.check(page.eval("viewer.state().t") == 2, "ArrowRight steps forward")
        page.key("ArrowLeft", "ArrowLeft", 37)
        c.check(page.eval("viewer.state().t") == 1, "ArrowLeft steps back")
        page.key("f", "KeyF", 70)
        c.check(page.eval("viewer.state().fov") == 0, "F selects the first agent's field of view")
        page.key("Escape", "Escape", 27)
        c.check(page.eval("viewer.state().fov") == -1, "Escape turns the field of view off")
        t = page.eval("(() => { const s = document.getElementById('scrub'); s.value = '3';"
                      " s.dispatchEvent(new Event('input')); return viewer.state().t; })()")
        c.check(t == 3, "the scrubber seeks (t=%s)" % t)
        page.eval("viewer.seek(0); document.getElementById('play').click()")
        deadline = time.time() + 20
        while time.time() < deadline and page.eval("viewer.state().t") < 5:
            time.sleep(0.2)
        st = page.eval("viewer.state()")
        c.check(st["t"] == 5 and not st["playing"], "Play runs to the last step and stops (%s)" % st["t"])
        t = page.eval("(() => { const e = document.getElementById('episode'); e.value = '1';"
                      " e.dispatchEvent(new Event('change')); return viewer.state(); })()")
        c.check(t["episode"] == 1 and t["t"] == 0 and t["steps"] == 1 and len(t["agents"]) == 3,
                "the episode selector opens episode 1 (%s)" % t)
        img_b, bx, by = page.grid_shot(os.path.join(out, "episode1.png"))
        c.check((img_b.width, img_b.height) == (11 * size, 9 * size),
                "episode 1's canvas is 11x9 cells (%dx%d px)" % (img_b.width, img_b.height))
        c.close_colour(cell_px(img_b, bx, by, 7, 9, corner, corner)[0], agent[2], "episode 1 agent 2 at (7,9)")
        page.key("]", "BracketRight", 221)
        c.check(page.eval("viewer.state().episode") == 0, "] wraps around to episode 0")
        page.page_shot(os.path.join(out, "page.png"))
        browser.pump(0.3)
        problems = page.problems()
        c.check(not problems, "the fixture viewer logs no errors: %s" % problems)

        # A viewer of random rollouts (the format `areq rollout` writes): every frame of every
        # episode draws without errors.
        page.clear_events()
        page.goto("file://" + rollout_html)
        n = page.eval("viewer.state().episodes")
        c.check(n == 4, "the rollout viewer holds 4 episodes (got %s)" % n)
        ends = page.eval("(() => { const r = []; for (let k = 0; k < 4; ++k) { viewer.setEpisode(k);"
                         " for (let t = 0; t <= viewer.state().steps; ++t) viewer.seek(t);"
                         " r.push(viewer.state().t); } return r; })()")
        expect = [len(json.loads(line)["steps"]) for line in open(rollout)]
        c.check(ends == expect, "each rollout episode plays to its last step %s (got %s)" % (expect, ends))
        page.eval("viewer.setEpisode(0); viewer.seek(10); viewer.setFov(1)")
        page.page_shot(os.path.join(out, "rollout.png"))
        browser.pump(0.3)
        problems = page.problems()
        c.check(not problems, "the rollout viewer logs no errors: %s" % problems)
    finally:
        browser.close()

    print("%d checks, %d failed; screenshots in %s" % (c.count, len(c.failures), out))
    return 1 if c.failures else 0


if __name__ == "__main__":
    sys.exit(main())
