#!/usr/bin/env python3
"""Measures the playground server (`beltsim-rapier serve`) as a page uses it, with the standard
library only: the frames per second an SSE client receives during the discharge of N disks on an
engine, the size of a frame, the round trip of /api/validate + /api/render (the server's part of
the latency from an edit to the redrawn geometry; the page adds its 120 ms wait for more typing
and the decoding of the SVG), and the server's resident memory idle and with the run going.

    python3 validation/playground/measure.py --bin target/release/beltsim-rapier --engine reference
"""
import argparse, http.client, json, os, statistics, subprocess, time, urllib.parse


def rss_kib(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return None


def request(host, port, method, path, body=None):
    c = http.client.HTTPConnection(host, port, timeout=600)
    c.request(method, path, body=body, headers={"Content-Type": "application/json"})
    r = c.getresponse()
    data = r.read()
    c.close()
    return r.status, data


def events(resp):
    name, data = "", []
    while True:
        line = resp.readline()
        if not line:
            return
        line = line.decode().rstrip("\n")
        if line == "":
            if data:
                yield name, "".join(data)
            name, data = "", []
        elif line.startswith("event:"):
            name = line[6:].strip()
        elif line.startswith("data:"):
            data.append(line[5:].lstrip())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default="target/release/beltsim-rapier")
    ap.add_argument("--engine", default="reference")
    ap.add_argument("--disks", type=int, default=1000)
    ap.add_argument("--seconds", type=float, default=20.0, help="wall time of discharge to count frames over [s]")
    a = ap.parse_args()
    server = subprocess.Popen([a.bin, "serve", "--port", "0"], stdout=subprocess.PIPE, text=True)
    try:
        url = urllib.parse.urlparse(server.stdout.readline().split(" ", 1)[1].strip())
        host, port = url.hostname, url.port
        time.sleep(0.5)
        idle = rss_kib(server.pid)
        config = {"disks": {"count": a.disks}, "run": {"max_crossings": None, "mode": "continuous"}}
        body = json.dumps(config)
        trips = []
        for _ in range(10):
            t0 = time.perf_counter()
            s1, _ = request(host, port, "POST", "/api/validate", body)
            s2, svg = request(host, port, "POST", "/api/render", body)
            trips.append(1e3 * (time.perf_counter() - t0))
            assert s1 == 200 and s2 == 200, (s1, s2)
        status, booked = request(host, port, "POST", "/api/runs", json.dumps({"engine": a.engine, "config": config}))
        assert status == 201, booked
        run_id = json.loads(booked)["id"]
        c = http.client.HTTPConnection(host, port, timeout=600)
        c.request("GET", f"/api/runs/{run_id}/events")
        resp = c.getresponse()
        t_open = time.perf_counter()
        first = None
        frames, sizes, rss, sim_t, dropped = 0, [], [], [], 0
        for name, data in events(resp):
            now = time.perf_counter()
            if name != "frame":
                continue
            f = json.loads(data)
            if first is None:
                first = now
                settle_wall = now - t_open
                t_first = f["t"]
            frames += 1
            sizes.append(len(data))
            dropped = f["dropped"]
            if frames % 20 == 0:
                rss.append(rss_kib(server.pid))
            if now - first >= a.seconds:
                sim_t = f["t"] - t_first
                break
        wall = time.perf_counter() - first
        request(host, port, "DELETE", f"/api/runs/{run_id}")
        c.close()
        print(json.dumps({
            "engine": a.engine,
            "disks": a.disks,
            "settling_wall_s": round(settle_wall, 1),
            "frames": frames,
            "wall_s": round(wall, 2),
            "frames_per_second": round(frames / wall, 2),
            "dropped_by_server": dropped,
            "simulated_time_per_wall_second": round(sim_t / wall, 3),
            "frame_bytes_median": int(statistics.median(sizes)),
            "validate_plus_render_ms_median": round(statistics.median(trips), 1),
            "validate_plus_render_ms_max": round(max(trips), 1),
            "svg_bytes": len(svg),
            "rss_idle_mib": round(idle / 1024, 1),
            "rss_one_run_mib_max": round(max(rss) / 1024, 1),
        }, indent=1))
    finally:
        server.kill()
        server.wait()


if __name__ == "__main__":
    main()
