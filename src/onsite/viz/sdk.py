"""Foxglove's SDK (``foxglove-sdk``, the ``viz`` extra), imported when first used.

The viz modules read it through these names, so the replay page and a fleet run without a live
view work without it; a recording or a live view without it is one line naming the extra.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from onsite.extras import deferred

if TYPE_CHECKING:
    import foxglove as foxglove
    from foxglove import channels as channels
    from foxglove import messages as messages
    from foxglove import websocket as websocket
else:
    WHAT = "a Foxglove recording or live view"
    foxglove = deferred("foxglove", "viz", WHAT)
    channels = deferred("foxglove.channels", "viz", WHAT)
    messages = deferred("foxglove.messages", "viz", WHAT)
    websocket = deferred("foxglove.websocket", "viz", WHAT)

__all__ = ["channels", "foxglove", "messages", "websocket"]
