"""Serve a GGUF model (the embedded one by default) over llama.cpp's OpenAI-compatible server.

    python -m onsite.language.serve --host 127.0.0.1 --port 8000 [--model PATH.gguf] [...]

Runs ``llama_cpp.server`` (``pip install 'onsite[serve]'``) with onsite's safe loading
settings and thread counts (half the CPUs, for generation and prompt batches alike); every
other option is the server's own. Then use ``--model openai:NAME
--base-url http://127.0.0.1:8000/v1``.
"""

from __future__ import annotations

import os
import sys

from onsite.errors import UsageError
from onsite.extras import require
from onsite.language.embedded import embedded_path
from onsite.language.llama_runtime import disable_extra_buffers


def main(argv: list[str] | None = None) -> None:
    """Start the server; blocks until it is stopped."""
    serve = require("llama_cpp.server.__main__", "serve", "serving a model").main
    args = list(sys.argv[1:] if argv is None else argv)
    if "--model" not in args:
        args = ["--model", str(embedded_path()), *args]
    threads = str(max(1, (os.cpu_count() or 2) // 2))
    for option in ("--n_threads", "--n_threads_batch"):
        if option not in args:
            args += [option, threads]
    disable_extra_buffers()
    sys.argv = ["llama_cpp.server", *args]
    serve()


if __name__ == "__main__":
    try:
        main()
    except UsageError as err:
        sys.exit(f"error: {err}")
