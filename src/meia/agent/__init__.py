"""The agent layer: the roles that decide, on top of the models, the memory and the controls.

* `templates`: prompt templates (``prompts/*.txt``) and their safe filling; token estimates.
* `roles`: `SummaryRole` (guest words -> goal dicts) and `PlanRole` (goals + MEM + skills + feedback
  -> plan steps): messages, parsing into typed objects, `RoleError`, and `ask` (the model call).
* `builtin`: `BuiltinModel`, the offline deterministic reasoner behind the model string ``builtin``.
* `nlu`: the built-in language understanding (lexicon + MiniLM embeddings).
* `instruct`: `InstructionAgent`, one instruction from words to a validated, executed plan.
* `ac_panel`: `ACPanelRole` / `ACPanelGuide`, the AC panel's buttons chosen from the head camera image.
* `seating`: `SeatingRole` and `choose_table` (a free table that fits the group and its wish, from MEM and the
  guests seen, `meia.perception.guests.GuestSightings`), `look_around` / `look_at_table` (the robot looks).
* `spatial`: `SpatialRole` and `answer_question` (where, how far, which way, a free window table, from MEM).

Nothing is imported here, so ``import meia.agent.builtin`` does not load the physics or the
sentence model.
"""
