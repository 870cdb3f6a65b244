"""Fixtures of the models tests: the chat-completions test server of ``tests/chat_server.py``.

`chat_server` is a started `ChatServer`: push answers built with its `ok(...)`, `fail(...)`,
`raw(...)` (static methods, so test modules never import the server module); each POST to
/v1/chat/completions takes the next one (an empty script answers ``ok("ok")``). Every request is
kept in ``requests`` with its headers (lower-case names), parsed JSON body and arrival time.
`api_key` sets OPENAI_API_KEY; `make_backend` builds OpenAIChatModels on the server.
"""

from chat_server import api_key, chat_server, make_backend  # noqa: F401 - fixtures
