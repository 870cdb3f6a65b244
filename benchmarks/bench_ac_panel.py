"""AC-panel VQA benchmark: the built-in reader on N random panel states, rendered. Prints JSON.

    .venv/bin/python benchmarks/bench_ac_panel.py [--n 50] [--seed 0]

Each trial sets a random AC state (power, set temperature 16..30, mode) and the room lights (on and
off in turn), places the robot at a standing spot within reach of the panel facing it (every fifth
trial exactly where ``move_to ac_panel`` stands after exploring), aims the head at the display
(`meia.eval.subtasks.panel_state` / `set_panel`, shared with the subtasks-v1 VQA trials),
renders the 320x240 head image and reads it with `meia.perception.device_state.read_ac_panel`. A trial
is correct when power, temperature and mode all match the simulator's state (the truth is read
only here, for scoring). "unread" counts trials where the reader said the display was not in view.
"""

from __future__ import annotations

import argparse
import json
import platform
import random
import statistics
import time

from meia.eval.subtasks import panel_state, set_panel


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--n", type=int, default=50, help="number of random panel states (default 50)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    if args.n < 1:
        ap.error("--n must be at least 1")

    from meia.perception.device_state import read_ac_panel
    from meia.sim.world import CafeWorld

    rng = random.Random(args.seed)
    w = CafeWorld(0)
    by_lights = {"on": [0, 0], "off": [0, 0]}
    fields = {"power": 0, "temperature": [0, 0], "mode": [0, 0]}
    unread, read_ms, render_ms, confidences = 0, [], [], []
    for k in range(args.n):
        state = panel_state(rng, k)  # the same draws as the subtasks-v1 VQA trials
        lights = state["lights"]
        set_panel(w, state)
        t = time.perf_counter()
        obs = w.robot.observe("head")
        render_ms.append((time.perf_counter() - t) * 1000)
        t = time.perf_counter()
        r = read_ac_panel(obs, w.describe_id)
        read_ms.append((time.perf_counter() - t) * 1000)
        ac = w.devices.ac  # the truth, for scoring only
        truth = (ac.power, ac.temperature, ac.mode) if ac.power == "on" else ("off", None, None)
        got = None if r is None else (r.power, r.temperature, r.mode)
        unread += r is None
        by_lights[lights][0] += got == truth
        by_lights[lights][1] += 1
        if r is not None:
            confidences.append(r.confidence)
            fields["power"] += r.power == ac.power
            if ac.power == "on" and r.power == "on":
                fields["temperature"][0] += r.temperature == ac.temperature
                fields["mode"][0] += r.mode == ac.mode
        if ac.power == "on":
            fields["temperature"][1] += 1
            fields["mode"][1] += 1
    w.close()
    correct = sum(v[0] for v in by_lights.values())
    print(json.dumps({
        "benchmark": "ac-panel-vqa-v1",
        "model": "builtin",
        "n": args.n,
        "seed": args.seed,
        "accuracy": round(correct / args.n, 4),
        "accuracy_by_lights": {k: round(c / n, 4) if n else None for k, (c, n) in by_lights.items()},
        "trials_by_lights": {k: n for k, (_, n) in by_lights.items()},
        "power_accuracy": round(fields["power"] / args.n, 4),
        "temperature_accuracy_when_on": round(fields["temperature"][0] / max(fields["temperature"][1], 1), 4),
        "mode_accuracy_when_on": round(fields["mode"][0] / max(fields["mode"][1], 1), 4),
        "unread": unread,
        "median_read_ms": round(statistics.median(read_ms), 2),
        "median_render_ms": round(statistics.median(render_ms), 2),
        "min_confidence_when_read": round(min(confidences), 3) if confidences else None,
        "python": platform.python_version(),
    }, indent=2))


if __name__ == "__main__":
    main()
