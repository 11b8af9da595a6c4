"""Load test of the web app on localhost (bounded; stops by itself).

Starts ``partfeeder serve`` on a free port, uploads the example part and sends
N (default 20) design requests at once (push, squeeze, fences, pull and trap
in turn) as one user, following each job to its end, while a probe fetches
the page and ``/api/health`` every 0.1 s; one second in, a second user asks
for one push design (the pool serves users round robin, so it does not wait
for the first user's queue).  Prints the jobs' latencies, the errors (there
should be none), and the page's response times during the load (the UI stays
responsive because designs run in worker processes, never on the event loop).

Usage::

    python benchmarks/bench_web_load.py [N] [--workers W]
    python benchmarks/bench_web_load.py --screenshot docs/figures/web.png

``--screenshot`` instead designs fences for the example part in headless
Chromium and saves the page (the README's figure).  ``--measure CMD ...``
runs a command (e.g. the browser tests) and prints the CPU time of its whole
process tree (server, workers, Chromium) and the load average::

    python benchmarks/bench_web_load.py --measure python3 -m pytest tests/web/test_e2e.py -q
"""

from __future__ import annotations

import argparse
import asyncio
import os
import statistics
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.web.browser import live_server  # noqa: E402

DEVICES = ("push", "squeeze", "fences", "pull", "trap")
OPTIONS = {"trap": {"kind": "gap"}}
LIMIT = 600.0  # seconds: the whole test stops after this


class TreeCPU:
    """CPU time (user + system) of this process's descendants (the server,
    its fork server and workers), sampled from ``/proc`` every 0.2 s and
    keeping each process's last value: a lower bound (a process's last 0.2 s
    are missed).  Linux only; 0 elsewhere."""

    def __init__(self) -> None:
        self.last: dict[int, float] = {}
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        tck = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100
        while not self._stop.is_set():
            kids: dict[int, list[tuple[int, float]]] = {}
            for d in os.listdir("/proc") if os.path.isdir("/proc") else []:
                if not d.isdigit():
                    continue
                try:
                    with open(f"/proc/{d}/stat") as f:
                        st = f.read()
                except OSError:
                    continue
                rest = st[st.rindex(")") + 2:].split()
                kids.setdefault(int(rest[1]), []).append(
                    (int(d), (int(rest[11]) + int(rest[12])) / tck))
            stack = [os.getpid()]
            while stack:
                for pid, cpu in kids.get(stack.pop(), []):
                    self.last[pid] = cpu
                    stack.append(pid)
            self._stop.wait(0.2)

    def stop(self) -> float:
        """Stop sampling; the CPU seconds seen."""
        self._stop.set()
        self._thread.join()
        return sum(self.last.values())


async def main(n: int, workers: int | None) -> int:
    import httpx

    load0 = os.getloadavg()
    cpu = TreeCPU()
    with live_server(workers=workers or 2, time_limit=300) as url:
        async with httpx.AsyncClient(base_url=url, timeout=60) as c:
            part = (await c.post("/api/examples/example_part.json")).json()["id"]
            probe: list[float] = []
            stop = asyncio.Event()

            async def probing() -> None:
                while not stop.is_set():
                    t = time.perf_counter()
                    r1 = await c.get("/")
                    r2 = await c.get("/api/health")
                    assert r1.status_code == r2.status_code == 200
                    probe.append(time.perf_counter() - t)
                    await asyncio.sleep(0.1)

            async def one(k: int, who: str = "alice") -> tuple[str, float, str | None]:
                dev = DEVICES[k % len(DEVICES)]
                t = time.perf_counter()
                r = await c.post("/api/jobs", json={"type": "design", "part": part,
                                                    "device": dev,
                                                    "options": OPTIONS.get(dev, {})},
                                 headers={"X-Partfeeder-Client": who})
                if r.status_code != 200:
                    return dev, time.perf_counter() - t, r.text
                jid = r.json()["id"]
                while True:
                    s = (await c.get(f"/api/jobs/{jid}", params={"wait": 30})).json()
                    if s["state"] in ("done", "error", "cancelled"):
                        return dev, time.perf_counter() - t, s["error"]

            prober = asyncio.create_task(probing())
            t0 = time.perf_counter()
            crowd = asyncio.gather(*(one(k) for k in range(n)))
            await asyncio.sleep(1.0)  # a second user arrives while the first one's queue waits
            other = await asyncio.wait_for(one(0, "bob"), LIMIT)
            results = await asyncio.wait_for(crowd, LIMIT)
            wall = time.perf_counter() - t0
            stop.set()
            await prober
    server_cpu = cpu.stop()
    load1 = os.getloadavg()
    errors = [(d, e) for d, _, e in results if e]
    lat = sorted(t for _, t, _ in results)
    print(f"{n} concurrent design requests, {workers or 2} workers: wall {wall:.1f} s, "
          f"errors {len(errors)}")
    print("| device | requests | latency min | median | max |")
    print("|---|---|---|---|---|")
    for dev in DEVICES:
        ts = sorted(t for d, t, _ in results if d == dev)
        if ts:
            print(f"| {dev} | {len(ts)} | {ts[0]:.1f} s | {statistics.median(ts):.1f} s | "
                  f"{ts[-1]:.1f} s |")
    print(f"| all | {n} | {lat[0]:.1f} s | {statistics.median(lat):.1f} s | {lat[-1]:.1f} s |")
    p = sorted(probe)
    med = 1000 * statistics.median(p)
    p95 = 1000 * p[int(0.95 * (len(p) - 1))]
    print(f"page + health during the load: {len(p)} probes, median {med:.0f} ms, "
          f"95th percentile {p95:.0f} ms, max {1000 * p[-1]:.0f} ms")
    print(f"a second user's push design, sent 1 s into the load: {other[1]:.1f} s"
          + (f" (error: {other[2]})" if other[2] else ""))
    print(f"CPU time of the server, its fork server and workers: {server_cpu:.1f} s "
          f"(sampled; a lower bound); load average (1 min) {load0[0]:.1f} before, "
          f"{load1[0]:.1f} after; {os.cpu_count()} cores")
    for d, e in errors:
        print(f"error ({d}): {e}")
    return 1 if errors or other[2] else 0


def screenshot(out: Path) -> int:
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select, WebDriverWait
    from tests.web.browser import chromium

    with live_server() as url, chromium() as d:
        d.set_window_size(1500, 1150)
        d.get(url + "/")
        wait = WebDriverWait(d, 180)
        wait.until(lambda d: d.execute_script("return document.body.dataset.ready") == "1")
        Select(d.find_element(By.ID, "example")).select_by_value("example_part.json")
        wait.until(lambda d: d.execute_script("return !!window.pf.part"))
        Select(d.find_element(By.ID, "device")).select_by_value("fences")
        d.find_element(By.ID, "design").click()
        wait.until(lambda d: d.execute_script("return !!window.pf.design"))
        d.find_element(By.ID, "trials").clear()
        d.find_element(By.ID, "trials").send_keys("100")
        d.find_element(By.ID, "validate").click()
        wait.until(lambda d: "%" in d.find_element(By.ID, "vresult").text)
        d.execute_script("window.scrollTo(0, 0)")
        d.execute_script("window.pf.anim.t0 = performance.now() - 1900")  # at the first fence
        time.sleep(0.3)
        d.save_screenshot(str(out))
    print(f"wrote {out}")
    return 0


def measure(cmd: list[str]) -> int:
    """Run ``cmd``; print its wall time, the CPU time of its process tree and
    the load average."""
    import subprocess

    load0 = os.getloadavg()
    cpu = TreeCPU()
    t = time.perf_counter()
    code = subprocess.call(cmd)
    wall = time.perf_counter() - t
    total = cpu.stop()
    print(f"{' '.join(cmd)}: exit {code}, wall {wall:.1f} s, CPU of the process tree "
          f"{total:.1f} s (sampled; a lower bound); load average (1 min) {load0[0]:.1f} "
          f"before, {os.getloadavg()[0]:.1f} after")
    return code


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", nargs="?", type=int, default=20)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--screenshot", type=Path, default=None)
    ap.add_argument("--measure", nargs=argparse.REMAINDER, default=None)
    a = ap.parse_args()
    if a.measure:
        sys.exit(measure(a.measure))
    sys.exit(screenshot(a.screenshot) if a.screenshot else asyncio.run(main(a.n, a.workers)))
