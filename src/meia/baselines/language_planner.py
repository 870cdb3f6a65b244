"""Language-Planner (Huang et al. 2022, "Language Models as Zero-Shot Planners"), as the MEIA paper adapted it.

* Example retrieval: the task line (the guest's words and table) is embedded with the packaged MiniLM; the most
  similar task of a pool of 10 examples (``prompts/language_planner_pool.json``, written for it) leads the prompt.
* Translation: every step text is mapped to the most similar *admissible action* (every skill call over the names in
  the robot's memory, worded by ``prompts/actions.json``) by cosine similarity of MiniLM embeddings.

``language-planner`` (needs a chat model): step by step, the planning LM continues the prompt
(``prompts/language_planner.txt``: the example, the task, the translated steps so far). ``samples`` replies are drawn
per step (the chat backends return one choice a call, so each sample is one call with temperature 0.7 and its own
seed). Each sample is translated; its score is ``cos + BETA * log p`` with ``p`` the share of samples that said the
same text (the chat API gives no token log-probabilities; with one sample the term is 0), minus ``REPEAT_PENALTY`` when
the action equals the step before it. The best-scoring action is appended; generation stops when the best score is
below ``CUTOFF``, when the LM says done, or after ``MAX_STEPS``. The paper's settings: CUTOFF 0.6, BETA 0.3.

``language-planner-retrieval`` (offline, no LM; reported under its own name, never as the LM method): the retrieved
example's steps, with "the guest's table" read as the speaking guest's table, each re-grounded to the most similar
admissible action. Both plans go through the one validator and executor (`meia.baselines.agents.execute_plan`).
"""

from __future__ import annotations

import json
import math
from collections import Counter
from functools import lru_cache
from importlib.resources import files

from meia.baselines.agents import admissible_actions, embed, execute_plan, make_executor

CUTOFF = 0.6
BETA = 0.3
REPEAT_PENALTY = 0.5
MAX_STEPS = 20
GUEST = "the guest's table"


@lru_cache(maxsize=None)
def _data(name: str):
    text = (files("meia.baselines") / "prompts" / name).read_text(encoding="utf-8")
    return json.loads(text) if name.endswith(".json") else text


def pool() -> list[dict]:
    return _data("language_planner_pool.json")["examples"]


def task_line(instruction: str, guest_table: str | None) -> str:
    where = f" (the guest sits at {guest_table.replace('_', ' ')})" if guest_table else ""
    return " ".join(instruction.split()) + where


def retrieve(task: str) -> tuple[int, float]:
    """(index, cosine) of the pool example whose task is most similar to `task`."""
    vecs = _pool_vectors()
    q = embed([task])[0]
    sims = vecs @ q
    i = int(sims.argmax())
    return i, float(sims[i])


@lru_cache(maxsize=1)
def _pool_vectors():
    return embed([e["task"] for e in pool()])


def action_words(step: dict) -> str:
    template = _data("actions.json")[step["skill"]]
    args = {k: str(v).replace("_", " ") for k, v in (step.get("args") or {}).items()}
    return template.format(**args) if args else template


class Translator:
    """Nearest admissible action by MiniLM cosine similarity."""

    def __init__(self, actions: list[dict]):
        self.actions = actions
        self.texts = [action_words(a) for a in actions]
        self.vectors = embed(self.texts)

    def nearest(self, text: str) -> tuple[dict, float, str]:
        sims = self.vectors @ embed([text])[0]
        i = int(sims.argmax())
        return self.actions[i], float(sims[i]), self.texts[i]


def _guest(text: str, guest_table: str | None) -> str:
    return text.replace(GUEST, guest_table.replace("_", " ")) if guest_table else text


def _start(robot, memory, instruction: str, guest_table: str | None):
    """What both variants begin with: the executor, the task line, the retrieved example (index, cosine) and
    the translator onto the admissible actions of this memory."""
    task = task_line(instruction, guest_table)
    index, sim = retrieve(task)
    return (make_executor(robot, memory), task, index, sim, pool()[index], Translator(admissible_actions(memory)))


def act_retrieval(robot, memory, instruction: str, guest_table: str | None, ctx: dict) -> dict:
    executor, task, index, sim, example, tr = _start(robot, memory, instruction, guest_table)
    plan, trace = [], []
    for text in example["steps"]:
        action, score, words = tr.nearest(_guest(text, guest_table))
        plan.append(action)
        trace.append({"step": text, "action": words, "cos": round(score, 4)})
    out = execute_plan(executor, plan)
    out.update(tokens=None, extra={"example": index, "example_task": example["task"], "example_cos": round(sim, 4),
                                   "translation": trace})
    return out


# ------------------------------------------------------------------ the LM variant
def prompt(example: dict, task: str, steps_so_far: list[str]) -> str:
    ex_steps = "\n".join(f"Step {i}: {s}" for i, s in enumerate(example["steps"], 1))
    so_far = "".join(f"Step {i}: {s}\n" for i, s in enumerate(steps_so_far, 1))
    return _data("language_planner.txt").format(example_task=example["task"], example_steps=ex_steps, task=task,
                                                steps_so_far=so_far, next=len(steps_so_far) + 1)


def _clean(text: str) -> str:
    line = (text or "").strip().splitlines()[0] if (text or "").strip() else ""
    if line.lower().startswith("step") and ":" in line:
        line = line.split(":", 1)[1]
    return line.strip().rstrip(".")


def plan_with_lm(model, tr: Translator, example: dict, task: str, samples: int = 1) -> tuple[list[dict], list, int]:
    """(plan, trace, tokens): the step-by-step generation and translation loop of the module doc."""
    plan, words, trace, tokens = [], [], [], 0
    for _ in range(MAX_STEPS):
        messages = [{"role": "user", "content": prompt(example, task, words)}]
        texts = []
        for k in range(max(1, samples)):
            opts = {"temperature": 0.7, "seed": k} if samples > 1 else {"temperature": 0.0}
            reply = model.chat(messages, **opts)
            tokens += int(reply.usage.get("total_tokens", 0))
            texts.append(_clean(reply.text))
        counts = Counter(texts)
        best = None
        for text, n in counts.items():
            if not text or text.lower() in ("done", "end", "finished"):
                cand = (float("-inf"), None, None, text)
            else:
                action, cos, atext = tr.nearest(text)
                score = cos + BETA * math.log(n / len(texts))
                if plan and action == plan[-1]:
                    score -= REPEAT_PENALTY
                cand = (score, action, atext, text)
            if best is None or cand[0] > best[0]:
                best = cand
        score, action, atext, text = best
        trace.append({"samples": dict(counts), "chosen": text, "action": atext,
                      "score": None if action is None else round(score, 4)})
        if action is None or score < CUTOFF:
            break
        plan.append(action)
        words.append(atext)
    return plan, trace, tokens


def act_lm(robot, memory, instruction: str, guest_table: str | None, ctx: dict) -> dict:
    executor, task, index, sim, example, tr = _start(robot, memory, instruction, guest_table)
    plan, trace, tokens = plan_with_lm(ctx["model"], tr, example, task, int(ctx.get("samples", 1)))
    out = execute_plan(executor, plan)
    out.update(tokens=tokens, extra={"example": index, "example_cos": round(sim, 4), "generation": trace})
    return out
