"""The agent layer: the roles that decide, on top of the models, the memory and the controls.

* `templates`: prompt templates (``prompts/*.txt``) and their safe filling; token estimates.
* `roles`: `SummaryRole` (guest words -> goal dicts) and `PlanRole` (goals + MEM + skills + feedback
  -> plan steps): messages, parsing into typed objects, `RoleError`, and `ask` (the model call).
* `builtin`: `BuiltinModel`, the offline deterministic reasoner behind the model string ``builtin``.
* `nlu`: the built-in language understanding (lexicon + MiniLM embeddings).
* `instruct`: `InstructionAgent`, one instruction from words to a validated, executed plan.

Nothing is imported here, so ``import meia.agent.builtin`` does not load the physics or the
sentence model.
"""
