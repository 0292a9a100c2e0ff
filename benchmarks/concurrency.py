"""Many tabs editing at once: do they all stay connected and agree with the server?

Starts a viewer on 127.0.0.1 (any free port), connects ``--clients`` tabs on
real websockets (``tests/viewer/raw_client.py``) and lets each make random,
valid edits (seek, step, brush, edit mode, clicks that add or erase obstacles,
checkboxes, colouring, undo/redo) as fast as it can for ``--seconds``, bounded
by ``--edits`` per tab. Meanwhile one more tab measures how long a plain action
(changing Edit mode, answered by the server's redraw of the mode text) takes to
be answered: the median and the worst.

Then it waits for the server to settle and checks, for every control, that the
value each tab shows is the server's; it counts tabs dropped, tracebacks logged,
and messages the gate refused (random valid edits should cause none).

Run: ``.venv/bin/python benchmarks/concurrency.py [--clients 10] [--seconds 30]``.
Exit status 1 if a tab was dropped, a traceback logged or a tab disagrees.
"""

from __future__ import annotations

import argparse
import logging
import random
import statistics
import sys
import threading
import time

from viewer_load import RawClient, TracebackCounter, controls, mismatches, panel, random_edit

from viewer.app import ViewerApp


def _probe(app: ViewerApp, tab: RawClient) -> float | None:
    mode = controls(app)["Edit mode"]
    value = next(option for option in mode.options[:3] if option != mode.value)
    sent = tab.update(str(mode._impl.uuid), value=value)
    return tab.wait_for(
        lambda m: m["type"] == "GuiUpdateMessage" and "_markdown" in m["updates"],
        since=sent,
        timeout=30.0,
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clients", type=int, default=10, help="tabs editing at once")
    parser.add_argument("--seconds", type=float, default=30.0, help="how long they edit")
    parser.add_argument("--edits", type=int, default=5000, help="most edits per tab")
    parser.add_argument("--seed", type=int, default=13)
    args = parser.parse_args(argv)
    if not (1 <= args.clients <= 50 and 0 < args.seconds <= 600):
        parser.error("--clients must be 1..50 and --seconds 0..600")

    tracebacks = TracebackCounter()
    logging.getLogger().addHandler(tracebacks)
    app = ViewerApp(port=0)
    tabs = [RawClient(app.url) for _ in range(args.clients)]
    prober = RawClient(app.url)
    counts = [0] * len(tabs)
    deadline = time.monotonic() + args.seconds

    def edit(index: int) -> None:
        rng = random.Random(args.seed + index)
        while time.monotonic() < deadline and counts[index] < args.edits and tabs[index].open:
            random_edit(rng, panel(app), tabs[index])
            counts[index] += 1
            time.sleep(rng.uniform(0.0, 0.01))

    try:
        time.sleep(1.0)
        refused_before = app.gate.refusals
        threads = [threading.Thread(target=edit, args=(i,)) for i in range(len(tabs))]
        for thread in threads:
            thread.start()
        answers = []
        while time.monotonic() < deadline:
            answers.append(_probe(app, prober))
            time.sleep(0.5)
        for thread in threads:
            thread.join()
        app.wait_rendered(timeout=60)
        time.sleep(2.0)
        everyone = [*tabs, prober]
        settle = time.monotonic() + 20
        wrong = mismatches(app, everyone)
        while wrong and time.monotonic() < settle:
            time.sleep(0.5)
            wrong = mismatches(app, everyone)
        dropped = sum(not tab.open for tab in everyone)
        answered = [a for a in answers if a is not None]
        print("| tabs | edits | edits/s | probe median | probe worst | unanswered "
              "| dropped | disagreeing controls | gate refusals | tracebacks |")  # fmt: skip
        print("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
        print(
            f"| {len(tabs)} | {sum(counts)} | {sum(counts) / args.seconds:.0f} "
            f"| {statistics.median(answered) * 1000:.0f} ms | {max(answered) * 1000:.0f} ms "
            f"| {len(answers) - len(answered)} | {dropped} | {len(wrong)} "
            f"| {app.gate.refusals - refused_before} | {tracebacks.count} |"
        )
        if wrong:
            print("disagreeing:", wrong[:10])
        return 1 if dropped or wrong or tracebacks.count else 0
    finally:
        for tab in [*tabs, prober]:
            tab.close()
        app.stop()


if __name__ == "__main__":
    sys.exit(main())
