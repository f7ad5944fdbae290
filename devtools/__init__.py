"""Servers for the test suite, the benchmarks and the documentation build; not part of gamellm.

`devtools.loopback`: an OpenAI-compatible chat server with no model behind it (call limits,
outages, held answers). `devtools.serve`: the embedded model behind llama.cpp's own server on a
loopback port (the `openai:MODEL@URL` path end to end). The repository root must be on
`sys.path` (tests/conftest.py, the benchmarks and docs/_ext put it there); Ray workers that call
into them need it on `PYTHONPATH`.
"""
