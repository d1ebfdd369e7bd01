"""The household service (``onsite serve``): a task queue in SQLite, a scheduler that runs tasks
concurrently on a fleet's free robots (each through ``onsite.run`` with the fleet as the
provider, journaled, resumed after a restart), an HTTP API and a live page.

Needs the ``service`` extra (FastAPI, uvicorn) for the API; the store and scheduler do not.
"""
