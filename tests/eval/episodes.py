"""Episode functions for the runner tests, and a small command that runs them (for subprocess tests)."""

from __future__ import annotations

import os
import sys
import time


def make(n: int, **extra) -> list[dict]:
    return [{"id": f"ep-{i:03d}", "x": i, **extra} for i in range(n)]


def sleepy(episode: dict, config: dict) -> dict:
    """Logs its start (id and pid) to config['counter'], sleeps, fails or interrupts on request."""
    if config.get("counter"):
        with open(config["counter"], "a") as f:
            f.write(f"{episode['id']} {os.getpid()}\n")
    time.sleep(config.get("sleep", 0.0))
    if episode.get("fail"):
        raise ValueError(f"episode {episode['id']} fails on purpose")
    if episode.get("interrupt"):
        raise KeyboardInterrupt
    if episode.get("bad_result"):
        return {"value": object()}
    return {"x": episode["x"], "square": episode["x"] ** 2, "tag": config.get("tag")}


SPEC = f"{__name__}:sleepy"


def main(argv: list[str]) -> int:
    """results counter n sleep workers"""
    from meia.eval.runner import run_episodes

    results, counter, n, sleep, workers = argv[0], argv[1], int(argv[2]), float(argv[3]), int(argv[4])
    try:
        run_episodes(make(n), SPEC, results, config={"counter": counter, "sleep": sleep, "tag": "t"},
                     benchmark="test-v1", workers=workers)
    except KeyboardInterrupt:
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
