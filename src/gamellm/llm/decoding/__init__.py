"""Decoding aids for local models: the schema filler and the grammar-friendly schema rewrite.

`schema_fill` writes a JSON answer of a fixed-shape schema by forcing its skeleton and letting the
model choose only the values; `grammar` rewrites a schema into the form llama.cpp's grammar
converter enforces fully. Both work on plain schemas and a small token-model interface.
"""

from __future__ import annotations
