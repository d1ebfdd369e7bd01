"""onsite: multi-robot task planning with distributed on-site knowledge."""

from onsite.errors import UsageError

__all__ = ["UsageError"]
__version__ = "0.1.0"
