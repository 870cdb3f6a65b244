"""The chat-completions test server of tests/chat_server.py (127.0.0.1, scripted replies) for the LM baselines."""

from chat_server import llm, llm_server, secret  # noqa: F401 - fixtures
