"""A viewer under steady use for a few minutes: does its memory level off?

Starts a viewer on 127.0.0.1 in a process of its own and keeps ``--clients``
tabs (real websockets, in this process) making random valid edits for
``--minutes`` (at most 30), while every few seconds one tab closes and a new
one opens, a small map is uploaded, and a half-finished upload is abandoned by
a tab that then closes (which the gate must free). The server process's
resident memory (its alone: the tabs are not in it) is sampled every
``--every`` seconds.

Printed: memory at the start and end, the growth rate over the first and the
second half of the run (MB/min; levelling off means the second is near 0),
edits made, tabs dropped, tracebacks, and bytes of unfinished uploads still
held at the end (must be 0). Exit status 1 if a tab was dropped, a traceback
logged or upload bytes are still held.

Run: ``.venv/bin/python benchmarks/soak.py [--minutes 3] [--clients 4] [--plot soak.png]``.
"""

from __future__ import annotations

import argparse
import random
import sys
import threading
import time

from viewer_load import RawClient, ServedViewer, random_edit

KEEP = 1000
"""Messages each tab remembers: the tabs only send, and must not grow this process without end."""

SMALL_MAP = b"..........\n..##......\n..##..#...\n......#...\n..........\n"


def slope(samples: list[tuple[float, float]]) -> float:
    """Least-squares growth of (seconds, MB) samples, in MB per minute."""
    if len(samples) < 2:
        return 0.0
    n = len(samples)
    mean_t = sum(t for t, _ in samples) / n
    mean_m = sum(m for _, m in samples) / n
    den = sum((t - mean_t) ** 2 for t, _ in samples) or 1.0
    return 60.0 * sum((t - mean_t) * (m - mean_m) for t, m in samples) / den


def draw(samples: list[tuple[float, float]], path: str) -> None:
    """The server's resident memory against time, as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(7, 3.5))
    axes.plot([t / 60 for t, _ in samples], [m for _, m in samples], marker=".")
    axes.set_xlabel("minutes")
    axes.set_ylabel("server RSS (MB)")
    axes.set_ylim(bottom=0)
    axes.set_title("Viewer soak: server memory under steady use")
    axes.grid(alpha=0.3)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=3.0, help="how long (at most 30)")
    parser.add_argument("--clients", type=int, default=4, help="tabs editing at once")
    parser.add_argument("--every", type=float, default=5.0, help="seconds between samples")
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument(
        "--plot", metavar="PNG", help="also draw the memory over time (needs matplotlib)"
    )
    parser.add_argument("--verbose", action="store_true", help="print every sample as it comes")
    args = parser.parse_args(argv)
    if not (0 < args.minutes <= 30 and 1 <= args.clients <= 20):
        parser.error("--minutes must be 0..30 and --clients 1..20")

    server = ServedViewer()
    rng = random.Random(args.seed)
    tabs = [RawClient(server.url, keep=KEEP) for _ in range(args.clients)]
    lock = threading.Lock()
    edits = [0]
    dropped = [0]
    stop = threading.Event()

    def edit(index: int) -> None:
        local = random.Random(args.seed * 100 + index)
        while not stop.is_set():
            with lock:
                tab = tabs[index]
            if tab.open:
                try:
                    random_edit(local, server.panel(), tab)
                    edits[0] += 1
                except Exception:  # the tab was closed under us by the churn below
                    pass
            time.sleep(local.uniform(0.005, 0.03))

    threads = [threading.Thread(target=edit, args=(i,), daemon=True) for i in range(len(tabs))]
    started = time.monotonic()
    samples: list[tuple[float, float]] = [(0.0, server.rss_mb())]
    try:
        time.sleep(1.0)
        for thread in threads:
            thread.start()
        end = started + args.minutes * 60
        while time.monotonic() < end:
            time.sleep(args.every)
            # Churn: one tab closes, a new one takes its place.
            index = rng.randrange(len(tabs))
            with lock:
                old, tabs[index] = tabs[index], RawClient(server.url, keep=KEEP)
            dropped[0] += 0 if old.open else 1
            old.close()
            button = server.panel().controls["Upload map"].uuid
            uploader = RawClient(server.url, keep=KEEP)
            time.sleep(0.2)
            uploader.upload(button, "soak.txt", SMALL_MAP)
            transfer = uploader.start_upload(button, "half.txt", 3 * 2**20, 3)
            uploader.upload_part(button, transfer, 0, b"." * 2**20)
            time.sleep(0.2)
            uploader.close()  # abandons the half-finished upload
            samples.append((time.monotonic() - started, server.rss_mb()))
            if args.verbose:
                print(
                    f"{samples[-1][0]:6.0f} s  {samples[-1][1]:6.1f} MB  {edits[0]} edits",
                    flush=True,
                )
        stop.set()
        for thread in threads:
            thread.join(timeout=5)
        server.settle(timeout=60)
        time.sleep(2.0)
        held = server.held_upload_bytes()
        tracebacks = server.tracebacks()
        lost = dropped[0] + sum(not t.open for t in tabs)
        half = len(samples) // 2
        first, second = slope(samples[: half + 1]), slope(samples[half:])
        minutes = (time.monotonic() - started) / 60
        print("| minutes | tabs | edits | RSS start | RSS end | growth 1st half | growth 2nd half "
              "| dropped | upload bytes held | tracebacks |")  # fmt: skip
        print("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
        print(
            f"| {minutes:.1f} | {len(tabs)} | {edits[0]} | {samples[0][1]:.0f} MB "
            f"| {samples[-1][1]:.0f} MB | {first:+.1f} MB/min | {second:+.1f} MB/min "
            f"| {lost} | {held} | {tracebacks} |"
        )
        if args.plot:
            draw(samples, args.plot)
        return 1 if lost or held or tracebacks else 0
    finally:
        stop.set()
        for tab in tabs:
            tab.close()
        server.stop()


if __name__ == "__main__":
    sys.exit(main())
