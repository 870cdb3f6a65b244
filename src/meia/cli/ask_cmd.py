"""``meia ask "QUESTION"``: the robot explores a scene and answers (the EQA answer loop, `meia.agent.eqa`).

    meia ask "Is there any teapot in the cafe?" --scene scene_003
    meia ask "What is the item on the same table as the lighter?" --scene data/my-eqa.json:scene_000 --json
    meia ask "Are the pen and the dice on the same table?" --seed 17 --model openai:gpt-4o --base-url http://127.0.0.1:8000/v1

The scene is one of a dataset file (``--scene ID`` in the packaged eqa-v1, or ``--scene FILE:ID``), a scene
generated from a seed (``--seed S``), or, with neither, the default cafe alone. Prints the answer, EC, UPC, PL
and the positions where the robot looked; with ``--json`` also the decisions.
"""

from __future__ import annotations

from pathlib import Path

import typer

from meia.cli import app, emit
from meia.errors import BadInput


def _scene(scene: str | None, seed: int | None):
    from meia.common.inputs import check_seed
    from meia.eqa.dataset import load_dataset

    if scene is not None and seed is not None:
        raise BadInput("give --scene or --seed, not both")
    if seed is not None:
        return check_seed(seed), f"seed {seed}"
    if scene is None:
        return None, "the default cafe"
    path, sep, sid = scene.rpartition(":")
    data = load_dataset(Path(path) if sep else None)
    sid = sid if sep else scene
    for s in data["scenes"]:
        if s["id"] == sid:
            return s, f"{sid} of {path if sep else 'eqa-v1'}"
    raise BadInput(f"no scene {sid!r} in {path if sep else 'the packaged eqa-v1'} "
                   f"(it has {data['scenes'][0]['id']} ... {data['scenes'][-1]['id']})")


@app.command()
def ask(
    question: str = typer.Argument(..., help="the question, e.g. 'Is there any teapot in the cafe?'"),
    scene: str = typer.Option(None, "--scene", help="a scene id of eqa-v1, or FILE:ID of another dataset file"),
    seed: int = typer.Option(None, "--seed", help="a scene generated from this seed"),
    model: str = typer.Option("builtin", "--model", help="builtin (offline reasoner) or openai:<model>"),
    base_url: str = typer.Option(None, "--base-url", help="OpenAI-compatible server, e.g. http://127.0.0.1:8000/v1"),
    api_key_env: str = typer.Option("OPENAI_API_KEY", "--api-key-env", help="environment variable holding the API key"),
    timeout: float = typer.Option(60.0, "--timeout", help="seconds to wait for one model reply"),
    max_steps: int = typer.Option(40, "--max-steps", help="decisions allowed before answering from what is known"),
    as_json: bool = typer.Option(False, "--json", help="print JSON"),
) -> None:
    """Explore the cafe and answer one question; prints the answer, EC, UPC and PL (cm)."""
    from meia.cli.outputs import watched
    from meia.cli.run_cmd import build_model

    if not question.strip():
        raise BadInput("the question is empty")
    if max_steps < 1:
        raise BadInput(f"bad --max-steps {max_steps}: must be >= 1")
    chosen, where = _scene(scene, seed)
    chat = watched(build_model(model, base_url, api_key_env, timeout))
    if getattr(chat, "name", "") == "builtin":
        from meia.agent.eqa import parse_question

        parse_question(question)  # the built-in reasoner's questions; anything else is bad input, before any work
    from meia.agent.eqa import EqaAgent
    from meia.perception.memory import MultimodalMemory
    from meia.sim.scenes import build_scene
    from meia.sim.world import CafeWorld

    world = CafeWorld(0) if chosen is None else build_scene(chosen)
    with world:
        agent = EqaAgent(world.robot_io(), MultimodalMemory(), model=chat, max_steps=max_steps)
        res = agent.ask(question)
    out = {"question": question, "scene": where, "model": res["model"], "answer": res["answer"], "ec": res["ec"],
           "upc": res["upc"], "pl_cm": res["pl_cm"], "forced": res["forced"], "positions": res["positions"],
           "decisions": [t for t in res["trace"] if t["event"] == "decision"]}

    def human(d):
        typer.echo(f"answer: {d['answer']}" + ("  (step limit reached: answered from what is known)" if d["forced"] else ""))
        typer.echo(f"EC {d['ec']}  UPC {d['upc']}  PL {d['pl_cm']:.1f} cm  (model {d['model']}, {d['scene']})")
        typer.echo("looked around at: " + ", ".join(f"({p[0]:.2f}, {p[1]:.2f})" for p in d["positions"]))

    emit(out, as_json, human)
