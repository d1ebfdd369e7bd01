"""The named planners, composed from the stages; their base class, registry and wrapper."""
